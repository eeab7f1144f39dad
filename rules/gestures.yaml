# How an operator asks for each change of the paper's four families and three parameters.
#
# Each gesture says which family the path is on (`from`), what the operator wants (`want`: a
# family, or parameters `up` or `down`), and the places where the operator pushes: `at` a
# vertex, or on a `segment` (its middle stretch by default, `along: [0.3, 0.7]`), each with a
# direction (`push`): `out`/`in` (away from or toward the path's centre), `normal out`/`normal
# in` (across the path there), `along`/`against` (the tool's motion), `across` (at right
# angles to the centre's direction, either way), `up`/`down`/`left`/`right`, `toward` a
# vertex, or a vector [dx, dz]. `order: any` takes the places in any order; `around` starts
# at any of them and goes round the list either way (for gestures that use neighbours).
# The simulated operator performs each gesture in many ways (sizes, periods, forces,
# timings, aim, direction errors): `nudge bench perception` measures the rules against them.

gestures:
  - name: triangle -> rectangle
    doc: pull straight out on the hypotenuse, where the missing corner would be
    from: triangle
    want: {shape: rectangle}
    places:
      - {segment: hypotenuse, along: [0.3, 0.7], push: normal out}

  - name: rectangle -> triangle
    doc: collapse the upper right corner, pushing it in toward the centre, twice
    from: rectangle
    want: {shape: triangle}
    places:
      - {at: upper_right, push: in}

  - name: rectangle -> cross
    doc: push in at the corners, any of the four, starting anywhere
    from: rectangle
    want: {shape: cross}
    places:
      - {at: lower_left, push: in}
      - {at: lower_right, push: in}
      - {at: upper_right, push: in}
      - {at: upper_left, push: in}

  - name: rectangle -> pick
    doc: lift the bottom side out of the path
    from: rectangle
    want: {shape: pick}
    places:
      - {segment: bottom, along: [0.25, 0.75], push: up}

  - name: pick -> rectangle
    doc: pull out at the bottom corners, where the part is picked and placed
    from: pick
    want: {shape: rectangle}
    places:
      - {at: pick_point, push: out}
      - {at: place_point, push: out}

  - name: cross -> rectangle
    doc: pull straight out at the corners of the arms' ends
    from: cross
    want: {shape: rectangle}
    places:
      - {at: c2, push: out}
      - {at: c4, push: out}
      - {at: c5, push: out}
      - {at: c7, push: out}
      - {at: c8, push: out}
      - {at: c10, push: out}
      - {at: c11, push: out}
      - {at: c1, push: out}

  - name: width up, pulls
    doc: pull straight out on the left and right sides, in turn
    from: rectangle
    want: {width: up}
    order: around
    places:
      - {segment: left, push: normal out}
      - {segment: right, push: normal out}

  - name: height up, pulls
    doc: pull straight out on the top and bottom sides, in turn
    from: rectangle
    want: {height: up}
    order: around
    places:
      - {segment: top, push: normal out}
      - {segment: bottom, push: normal out}

  - name: width up, push
    doc: push along the motion on the top or the bottom side (a reflex)
    from: rectangle
    want: {width: up}
    places:
      - {segment: top, along: [0.25, 0.75], push: along}
      - {segment: bottom, along: [0.25, 0.75], push: along}

  - name: width down, push
    doc: push against the motion on the top or the bottom side (a reflex)
    from: rectangle
    want: {width: down}
    places:
      - {segment: top, along: [0.25, 0.75], push: against}
      - {segment: bottom, along: [0.25, 0.75], push: against}

  - name: height up, push
    doc: push along the motion on the left or the right side (a reflex)
    from: rectangle
    want: {height: up}
    places:
      - {segment: right, along: [0.25, 0.75], push: along}
      - {segment: left, along: [0.25, 0.75], push: along}

  - name: height down, push
    doc: push against the motion on the left or the right side (a reflex)
    from: rectangle
    want: {height: down}
    places:
      - {segment: right, along: [0.25, 0.75], push: against}
      - {segment: left, along: [0.25, 0.75], push: against}

  - name: thickness up
    doc: pull straight out across the cross's arms, on any arm's long edges
    from: cross
    want: {thickness: up}
    places:
      - {segment: [c2, c3], push: normal out}
      - {segment: [c3, c4], push: normal out}
      - {segment: [c5, c6], push: normal out}
      - {segment: [c6, c7], push: normal out}
      - {segment: [c8, c9], push: normal out}
      - {segment: [c9, c10], push: normal out}
      - {segment: [c11, c12], push: normal out}
      - {segment: [c12, c1], push: normal out}

  - name: thickness down
    doc: push straight in across the cross's arms, on any arm's long edges
    from: cross
    want: {thickness: down}
    places:
      - {segment: [c2, c3], push: normal in}
      - {segment: [c3, c4], push: normal in}
      - {segment: [c5, c6], push: normal in}
      - {segment: [c6, c7], push: normal in}
      - {segment: [c8, c9], push: normal in}
      - {segment: [c9, c10], push: normal in}
      - {segment: [c11, c12], push: normal in}
      - {segment: [c12, c1], push: normal in}

  # The paper's stress test (section 6): width and height gestures on pick-and-place change
  # the parameter and must not turn it into a rectangle.
  - name: pick, width up
    doc: pull straight out on the two vertical legs, in turn
    from: pick
    want: {width: up}
    order: around
    stress: true
    places:
      - {segment: lift, push: normal out}
      - {segment: lower, push: normal out}

  - name: pick, height up
    doc: push along the motion on a vertical leg (a reflex)
    from: pick
    want: {height: up}
    stress: true
    places:
      - {segment: lift, along: [0.3, 0.7], push: along}
      - {segment: lower, along: [0.3, 0.7], push: along}
