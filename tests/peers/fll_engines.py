"""Run FLL engines in pyfuzzylite: read a JSON job on stdin, write the outputs on stdout.

This runs in a venv of its own (pyfuzzylite pins numpy<2, which nudge cannot use), so it
imports nothing of nudge. The job: {agent: {"fll": text, "outputs": [name, ...],
"inputs": [{variable: value, ...}, ...]}}; the answer: {agent: {output: [value, ...]}}, NaN
as null. JSON floats are written with repr, so they round-trip exactly.
"""

import json
import math
import sys

import fuzzylite as fl


def main() -> None:
    job = json.load(sys.stdin)
    answer = {}
    for agent, task in job.items():
        engine = fl.FllImporter().from_string(task["fll"])
        if not engine.is_ready():
            raise SystemExit(f"{agent}: engine not ready")
        results = {name: [] for name in task["outputs"]}
        for inputs in task["inputs"]:
            for name, value in inputs.items():
                engine.input_variable(name).value = value
            engine.process()
            for name in task["outputs"]:
                value = float(engine.output_variable(name).value)
                results[name].append(None if math.isnan(value) else value)
        answer[agent] = results
    json.dump(answer, sys.stdout)


if __name__ == "__main__":
    main()
