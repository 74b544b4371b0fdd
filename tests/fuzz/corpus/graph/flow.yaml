graph: g
nodes: {a: {type: synthetic_rgbd}, b: {type: trajectory_writer, inputs: {in: a.truth}, params: {path: p}}}
