places:
  A: [1, 2]
