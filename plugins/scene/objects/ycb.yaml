# Ten YCB objects (Calli et al. 2015) as box / cylinder / sphere proxies, standing upright (the
# banana lying), with their published sizes (baxter-arm.md) and their packaging's dominant colour.
# The ten are ones the simulated Baxter's parallel gripper can hold: its fingers close from 3.0 to
# 7.17 cm apart (plugins/baxter/urdf), so every object's narrowest side lies between them. The
# Rubik's cube is a standard 57-mm one (YCB 077), the tennis ball a regulation one (YCB 056,
# 6.5 cm); docs/scene.md says which objects the set had before and why they went.
# Box size: [x, y, height]; cylinder: [diameter, diameter, height]; sphere: [d, d, d].
# Units: metres, kilograms, RGB 0-255.
name: ycb
doc: ten YCB objects as box/cylinder/sphere proxies of their published sizes and colours
classes:
  - {name: foam_brick, shape: box, size: [0.050, 0.075, 0.050], colour: [200, 55, 45], mass: 0.028}
  - {name: cracker_box, shape: box, size: [0.060, 0.158, 0.210], colour: [205, 45, 35], mass: 0.411}
  - {name: sugar_box, shape: box, size: [0.038, 0.089, 0.175], colour: [240, 225, 120], mass: 0.514}
  - {name: tomato_soup_can, shape: cylinder, size: [0.066, 0.066, 0.101], colour: [175, 30, 40], mass: 0.349}
  - {name: mustard_bottle, shape: box, size: [0.050, 0.085, 0.175], colour: [245, 200, 20], mass: 0.603}
  - {name: banana, shape: box, size: [0.036, 0.190, 0.036], colour: [235, 210, 70], mass: 0.066}
  - {name: pudding_box, shape: box, size: [0.035, 0.110, 0.089], colour: [120, 75, 45], mass: 0.187}
  - {name: rubiks_cube, shape: box, size: [0.057, 0.057, 0.057], colour: [235, 235, 235], mass: 0.100}
  - {name: potted_meat_can, shape: box, size: [0.050, 0.097, 0.082], colour: [70, 130, 60], mass: 0.370}
  - {name: tennis_ball, shape: sphere, size: [0.065, 0.065, 0.065], colour: [205, 225, 55], mass: 0.058}
