# How an operator asks for the diamond (rules/diamond.nudge) and back. The fields are those
# of gestures.yaml.

gestures:
  - name: rectangle -> diamond
    doc: pull straight out at the middles of two neighbouring sides, in turn
    from: rectangle
    want: {shape: diamond}
    order: around
    places:
      - {segment: bottom, along: [0.4, 0.6], push: normal out}
      - {segment: right, along: [0.4, 0.6], push: normal out}
      - {segment: top, along: [0.4, 0.6], push: normal out}
      - {segment: left, along: [0.4, 0.6], push: normal out}

  - name: diamond -> rectangle
    doc: pull out at the middle of a side, toward the corner the box would have there
    from: diamond
    want: {shape: rectangle}
    places:
      - {segment: [bottom_tip, right_tip], along: [0.35, 0.65], push: toward rectangle.lower_right}
      - {segment: [right_tip, top_tip], along: [0.35, 0.65], push: toward rectangle.upper_right}
      - {segment: [top_tip, left_tip], along: [0.35, 0.65], push: toward rectangle.upper_left}
      - {segment: [left_tip, bottom_tip], along: [0.35, 0.65], push: toward rectangle.lower_left}
