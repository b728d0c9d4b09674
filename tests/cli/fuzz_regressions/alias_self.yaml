# an alias inside the list it names
experiment: reg
algorithms: [oracle]
plant:
  x0: &x [0, 0, *x]
