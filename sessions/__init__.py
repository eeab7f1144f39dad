"""Sessions and their records: impulse scripts and the scripted operator, assembling and
running a session on a robot, replaying recorded force logs and bags, and the run folder a
session leaves (streamed events and trace, their schemas, the figure drawn from them)."""
