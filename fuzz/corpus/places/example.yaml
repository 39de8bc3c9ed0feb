# Named places in the map frame (m, rad)
places:
  FrontDoor: [1.0, 0.5, 0.0]
  Fridge: [6.2, 3.1, 1.57]  # comment
