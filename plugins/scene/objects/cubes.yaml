# The paper's simulation objects: nine 5 cm cubes, each with its digit printed on the top face.
# Colours are distinct from each other and from the blue table. Units: metres, kilograms, RGB 0-255.
name: cubes
doc: nine 5 cm cubes with the digits 1-9 on their tops (the paper's simulation set)
classes:
  - {name: "1", shape: box, size: [0.05, 0.05, 0.05], colour: [220, 40, 40], label: "1", mass: 0.5}
  - {name: "2", shape: box, size: [0.05, 0.05, 0.05], colour: [245, 140, 30], label: "2", mass: 0.5}
  - {name: "3", shape: box, size: [0.05, 0.05, 0.05], colour: [240, 220, 50], label: "3", mass: 0.5}
  - {name: "4", shape: box, size: [0.05, 0.05, 0.05], colour: [60, 175, 70], label: "4", mass: 0.5}
  - {name: "5", shape: box, size: [0.05, 0.05, 0.05], colour: [150, 70, 180], label: "5", mass: 0.5}
  - {name: "6", shape: box, size: [0.05, 0.05, 0.05], colour: [245, 130, 190], label: "6", mass: 0.5}
  - {name: "7", shape: box, size: [0.05, 0.05, 0.05], colour: [240, 240, 235], label: "7", mass: 0.5}
  - {name: "8", shape: box, size: [0.05, 0.05, 0.05], colour: [140, 90, 50], label: "8", mass: 0.5}
  - {name: "9", shape: box, size: [0.05, 0.05, 0.05], colour: [60, 200, 200], label: "9", mass: 0.5}
