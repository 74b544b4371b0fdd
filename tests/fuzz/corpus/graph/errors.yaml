graph: bad
nodes:
  a:
    type: sift
    inputs: { frame: nowhere.frame }
  a:
    type: unknown
