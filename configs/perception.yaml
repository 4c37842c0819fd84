# Perception settings of `dsavoid fit` (include/dsavoid/perception/
# perception_config.h). These are the built-in defaults: `dsavoid fit`
# without --config behaves exactly as with this file. Every key is optional;
# unknown keys, wrong types and values out of range are errors naming the
# field. Lengths are metres, in the frame of the point cloud.
version: 1

# Step 1: filters, applied in this order.
filter:
  # Keep only points with min <= p <= max on every axis (cloud frame);
  # null keeps every point. Example: {min: [-1, -1, 0], max: [1, 1, 1.5]}.
  crop_box: null
  # Edge of the voxel grid cells (m): each occupied cube becomes the
  # centroid of its points. 0 disables the grid. >= 0.
  voxel_size: 0.005
  # Statistical outlier removal: a point is dropped if its mean distance to
  # its `neighbours` nearest neighbours exceeds mean + std_ratio * stddev of
  # that distance over the cloud. Skipped for clouds of <= neighbours points.
  outliers:
    enabled: true
    neighbours: 20     # k >= 1
    std_ratio: 2.0     # > 0; smaller drops more

# Step 2: the supporting plane (a table), found by RANSAC, kept as an
# obstacle and removed from the object points.
plane:
  enabled: true               # false: no plane; every point is an object point
  distance_threshold: 0.01    # m, > 0: largest distance of a plane inlier
  max_iterations: 1000        # RANSAC iterations, >= 1
  probability: 0.99           # RANSAC confidence, in (0, 1)
  min_inliers: 500            # fewer inliers: no plane, >= 3
  # A supporting plane carries its objects on the sensor's side (the PCD
  # VIEWPOINT). Points over the plane's footprint more than 3 distance
  # thresholds behind it are counted; the plane is rejected when they
  # outnumber those in front and exceed max_behind_fraction x inliers (a
  # wall or the far floor behind the table, a face of a box). In [0, 1].
  max_behind_fraction: 0.02
  # Planes tried, >= 1: after a rejection, RANSAC runs again without the
  # rejected plane's inliers.
  max_attempts: 3
  # The up direction in the cloud frame if known, e.g. [0, -1, 0] for a
  # level camera with y down; then only planes whose normal is within
  # max_tilt_deg (in (0, 90]) of it can be the support. null: any plane.
  up: null
  max_tilt_deg: 20
  # Object points once a plane is found: all (every non-inlier), above
  # (on the sensor's side), above_footprint (above and over the footprint:
  # the objects standing on the table).
  objects: above_footprint
  # Growth of the footprint (the inliers' in-plane bounding rectangle), m,
  # >= 0, for above_footprint and the behind test.
  footprint_margin: 0.02
  # A small cluster within fragment_bands x max(distance_threshold, the
  # inliers' RMS) of a plane, over its footprint, is a fragment of it (or
  # noise on it): enclosed as it is, not completed behind the plane. >= 0.
  fragment_bands: 3
  # The table obstacle (paper Sec. 8.3.1): a flat superellipsoid
  # (u/a)^(2p) + (v/b)^(2p) + (w/c)^(2q) in the plane frame, its top face
  # `margin` above the highest inlier, its in-plane axes the exact scale of
  # the footprint that contains every inlier, plus the margin.
  envelope:
    thickness: 0.04       # m, > 0: 2c (grown if the inliers spread more)
    in_plane_power: 3     # p > 1/2 (1 is round; larger is more rectangular)
    across_power: 2       # q > 1/2
    margin: 0.005         # m, >= 0

# Step 3: Euclidean clustering of the object points.
clustering:
  tolerance: 0.02      # m, > 0: largest gap between points of one cluster
  min_points: 100      # >= 1: smaller clusters are dropped (noise)
  max_points: 200000   # >= min_points: larger clusters are dropped
  max_clusters: 50     # >= 1: only the largest this many are fitted
  # Clusters below min_points are reported (report: small_clusters, with
  # their points and extent) and enclosed by a small ellipsoid unless they
  # are noise: fewer than noise_points points AND an extent (largest side
  # of their principal-axes box) below noise_extent.
  small:
    enclose: true       # false: report them only
    noise_points: 10    # >= 1
    noise_extent: 0.05  # m, >= 0

# Steps 4-7: the envelope of each cluster (envelope_fit.h): single-view
# completion, a superquadric fitted with Ceres and scaled to contain every
# point, or the convex-hull polytope when the superquadric is not good.
fit:
  noise_margin: 0.002     # m, >= 0: clearance of every point inside a
                          # superquadric; outward shift of hull planes
  max_volume_ratio: 1.6   # > 1: a superquadric larger than this times the
                          # cluster's convex hull is loose: hull instead
  superquadric_factor: 1.1  # >= 1: the superquadric is kept only if at most
                            # this times the hull polytope envelope's volume
  flat_ratio: 0.05        # [0, 1): flat if sigma3 < flat_ratio sigma1 (PCA)
  collinear_ratio: 0.05   # [0, 1): collinear if sigma2 < collinear_ratio
                          # sigma1; degenerate clusters go to the hull
  min_thickness: 0.001    # m, > 0: degenerate clusters are thickened by
                          # max(noise_margin, min_thickness) to get a 3-D hull
  min_points: 20          # >= 1: smaller clusters skip the fit (hull)
  polytope_smoothing: 0.05  # [1e-4, 1]: rounding r of the hull polytope;
                            # its envelope lies within (1 + r) x the hull
  # A single view shows only the front of an object: every visible point
  # gets a virtual twin behind it on its viewing ray, mirrored about a plane
  # across the view at the depth of the object's silhouette (assumes a
  # convex object symmetric about that plane; docs/perception.md).
  partial_view:
    enabled: true
    min_depth_ratio: 1.0  # >= 0: the object is at least this times its
                          # smaller visible width deep
    extend_to_support_plane: true  # with a plane: envelopes reach down to it
    size_weight: 0.0      # >= 0: the superquadric fit's size prior for
                          # partial views (fit.superquadric.size_weight);
                          # 0: off
    # Decide per cluster whether it was seen from the viewpoint or all
    # around (viewpoint inside its hull, or >= 20 % of its points behind
    # others on the same ray: docs/perception.md); complete single views
    # only.
    detect_full_view: true
  # Per-object outliers (single_object.h): a point off the robust
  # superquadric by more than max(residual_ratio x robust scale,
  # min_residual x size) and isolated (in a group of fewer than
  # min_group_points within link_ratio x the sample spacing) is left out.
  # Off in scene mode (the filter's outlier removal runs first); on in
  # `dsavoid fit --single` (unless --keep-outliers).
  outliers:
    enabled: false
    residual_ratio: 4     # > 0
    min_residual: 0.03    # >= 0, fraction of the largest half extent
    link_ratio: 3         # > 0
    min_neighbours: 4     # >= 1: neighbours of a core point of a group
    min_group_points: 10  # >= 1
    min_points: 50        # >= 1: smaller clouds are left as they are
  hull:
    merge_angle_deg: 5    # [0, 30]: hull facets closer than this in angle
                          # merge into one plane
    max_planes: 100       # 0 (no limit) or >= 4: if more planes remain, the
                          # merge angle widens (each plane costs a dot
                          # product per Gamma evaluation)
  # Convex decomposition of concave clusters (convex_decomposition.h,
  # docs/perception.md): with max_parts > 1 a cluster is split by planes
  # into up to max_parts parts, one obstacle each (object<id>_part<k>),
  # while a split removes at least min_gain of the cluster's hull volume.
  # 1 = off (the default until validation says otherwise).
  decomposition:
    max_parts: 1          # [1, 64]
    min_gain: 0.05        # (0, 1): fraction of the hull volume a split
                          # must remove (and the union must save of the
                          # single envelope)
    overlap_ratio: 1.0    # >= 0: neighbour radius h of the cut points, in
                          # sample spacings (0: no cut points)
    min_part_points: 30   # >= 4
    positions: 8          # >= 1: plane offsets tried per normal
    face_normals: 4       # >= 0: largest hull faces tried as normals
    max_search_points: 300  # >= 20: points of the plane search per part
  # The Ceres superquadric fit (superquadric_fit.h).
  superquadric:
    max_iterations: 100          # Levenberg-Marquardt iterations, >= 1
    function_tolerance: 1.0e-5   # stop at this relative cost decrease, (0, 1)
    parameter_tolerance: 1.0e-5  # or at this relative step size, (0, 1)
    max_fit_points: 256      # >= 20: larger clusters are subsampled for the
                             # surface fit (the enclosing step uses all)
    axis_probe_iterations: 3 # >= 0: short solves with each principal axis
                             # as the z axis pick the best one; 0: no probes
    axis_probe_points: 64    # >= 20: points of those probes
    try_all_axes: false      # full solves with every axis instead (slower)
    loss_scale: 0.02         # > 0: Cauchy loss scale, fraction of the
                             # cluster size (larger residuals = outliers)
    size_weight: 0.0         # >= 0: size prior (Solina-Bajcsy): among the
                             # superquadrics through the points the smallest
                             # wins; 0: off (full views)
    eps_min: 0.1             # exponent bounds, 0.1 <= eps_min < eps_max
    eps_max: 1.9             # <= 1.9: every envelope is convex and C1
    max_axis_ratio: 1.5      # > 1: largest axis, in cluster sizes (partial
                             # views otherwise admit huge thin slabs)
    tighten_evaluations: 300 # >= 20: budget of the step that minimises the
                             # enclosed volume after the fit

# Organized clouds (an image grid: PCD HEIGHT > 1, a depth camera) skip the
# voxel grid, the k-d tree and RANSAC: steps 1-3 run on a decimated depth
# image (organized_segmentation.h). filter.voxel_size, plane.distance_threshold,
# plane.objects, plane.envelope and clustering.* keep their meaning.
organized:
  enabled: true           # false: organized clouds take the path above
  block_size: 0           # >= 0: pixels per cell edge; 0: the smallest b
                          # whose footprint b z_med / f at the median range
                          # is at least filter.voxel_size
  max_block_size: 4       # >= 1: cap of the automatic block size
  normal_window: 0.015    # m, > 0: half width of the normal averaging window
  normal_angle_deg: 12    # (0, 90): neighbours on one plane differ less
  min_plane_extent: 0.4   # m, > 0: shorter footprint side of a plane (floor,
                          # wall, table top); smaller planar patches are
                          # object points
  axial_noise: [0.0012, 0.0019]  # sigma(z) = a + b (z - 0.4)^2 (m): plane
                          # threshold max(distance_threshold, 3 sigma / block)
  threads: 2              # >= 1: threads for the envelope fits
