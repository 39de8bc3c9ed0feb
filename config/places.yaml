# Named places in the map frame (m, rad)
places:
  FrontDoor: [0.7, 0.8, 3.14]
  Hallway: [5.0, 0.8, 0.0]
  Bathroom: [9.2, 0.8, 0.0]
  LivingRoom: [3.5, 3.0, 1.57]
  Sofa: [1.5, 5.1, 3.14]
  Fridge: [6.25, 3.6, 1.57]
  KitchenTable: [7.7, 2.1, 1.57]
  Bed: [8.5, 5.9, 1.57]
