# Ten YCB objects (Calli et al. 2015) as box / cylinder / sphere proxies, standing upright, with
# their published sizes (baxter-arm.md) and their packaging's dominant colour.
# Box size: [x, y, height]; cylinder: [diameter, diameter, height]; sphere: [d, d, d].
# Units: metres, kilograms, RGB 0-255.
name: ycb
doc: ten YCB objects as box/cylinder/sphere proxies of their published sizes and colours
classes:
  - {name: master_chef_can, shape: cylinder, size: [0.102, 0.102, 0.139], colour: [40, 95, 185], mass: 0.414}
  - {name: cracker_box, shape: box, size: [0.060, 0.158, 0.210], colour: [205, 45, 35], mass: 0.411}
  - {name: sugar_box, shape: box, size: [0.038, 0.089, 0.175], colour: [240, 225, 120], mass: 0.514}
  - {name: tomato_soup_can, shape: cylinder, size: [0.066, 0.066, 0.101], colour: [175, 30, 40], mass: 0.349}
  - {name: mustard_bottle, shape: box, size: [0.050, 0.085, 0.175], colour: [245, 200, 20], mass: 0.603}
  - {name: tuna_fish_can, shape: cylinder, size: [0.085, 0.085, 0.033], colour: [190, 185, 170], mass: 0.171}
  - {name: pudding_box, shape: box, size: [0.035, 0.110, 0.089], colour: [120, 75, 45], mass: 0.187}
  - {name: gelatin_box, shape: box, size: [0.028, 0.085, 0.073], colour: [225, 85, 125], mass: 0.097}
  - {name: potted_meat_can, shape: box, size: [0.050, 0.097, 0.082], colour: [70, 130, 60], mass: 0.370}
  - {name: apple, shape: sphere, size: [0.075, 0.075, 0.075], colour: [200, 30, 35], mass: 0.068}
