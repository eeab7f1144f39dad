# How an operator asks for the ellipse (rules/ellipse.nudge) and back. The fields are those
# of gestures.yaml.

gestures:
  - name: rectangle -> ellipse
    doc: push across the corners, along the curve the path would take there
    from: rectangle
    want: {shape: ellipse}
    places:
      - {at: lower_left, push: across}
      - {at: lower_right, push: across}
      - {at: upper_right, push: across}
      - {at: upper_left, push: across}

  - name: ellipse -> rectangle
    doc: pull out on the curve, toward the corner the box would have there
    from: ellipse
    want: {shape: rectangle}
    places:
      - {segment: upper_right_arc, along: [0.35, 0.65], push: toward rectangle.upper_right}
      - {segment: upper_left_arc, along: [0.35, 0.65], push: toward rectangle.upper_left}
      - {segment: lower_left_arc, along: [0.35, 0.65], push: toward rectangle.lower_left}
      - {segment: lower_right_arc, along: [0.35, 0.65], push: toward rectangle.lower_right}
