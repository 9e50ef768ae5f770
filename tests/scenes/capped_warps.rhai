// Issue regression: nested twists and a bend under smooth blends. Under "keep the best candidate
// at the step cap" every background ray used to crawl to the cap and come back a hit (82.6 % hit
// mismatch against the f64 reference, 11.9 dB).
scene(smooth_union(((smooth_intersect(cone(0.441, 0.570), box(0.210, 0.773, 0.103).rotate_x(2.427), 0.246) - smooth_intersect(cone(0.469, 0.801).translate(0.379, 0.584, -0.025), sphere(0.416).rotate_y(1.572), 0.139).twist(0.892)).rotate_z(2.431) | ((capsule(vec3(0.268, -0.235, 0.505), vec3(-0.550, -0.532, 0.459), 0.291).translate(0.286, -0.279, 0.017) & capsule(vec3(0.031, -0.206, -0.337), vec3(-0.515, 0.060, -0.497), 0.129).translate(0.213, 0.857, 0.054)).translate(0.299, 0.073, 0.606) & smooth_difference(octahedron(0.663).twist(-0.715), octahedron(0.813), 0.099)).twist(0.817)).bend(0.413), box(0.382, 0.757, 0.769).round(0.075), 0.378).rotate_z(-1.713))
  .camera(vec3(2.314, 5.680, -0.700), vec3(0.146, 0.042, -0.263), 29.332)
  .light(vec3(4.0, 5.0, 3.0), 0.7)
