name: carton
source: "procedural mesh data/meshes/carton.off (scripts/library_fixtures.sh: box 0.07 x 0.07 x 0.195 m), dsavoid library add --mesh, 2000 samples"
envelope:
  center: [0, 0, 0]
  orientation: [1, 0, 0, 0]
  shape: {type: superquadric, axes: [0.1049770349344693, 0.037701631041188136, 0.03767594030969444], eps: [0.1, 0.10000000000011802]}
descriptor:
  from: points
  points: carton_points.csv
