name: can
source: "procedural mesh data/meshes/can.off (scripts/library_fixtures.sh: cylinder r 0.034 m, h 0.102 m), dsavoid library add --mesh, 2000 samples"
envelope:
  center: [0, 0, 0]
  orientation: [1, 0, 0, 0]
  shape: {type: superquadric, axes: [0.03628356196980834, 0.03630287269472954, 0.05463195987856847], eps: [0.1, 0.9971157648242924]}
descriptor:
  from: points
  points: can_points.csv
