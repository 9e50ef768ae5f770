// Smooth blends with tiny k (1e-6): numerically the plain CSG, but through the blend formula.
let a = sphere(1.0).smooth_union(box(0.6, 0.6, 1.4), 0.000001);
let b = a.smooth_difference(cylinder(0.3, 2.0).rotate_x(PI / 2.0), 0.000001);
let c = b.smooth_intersect(sphere(1.25), 0.000001);
scene(c.material(normal_phong(1.0, 12.0)))
  .camera(vec3(3.0, 2.0, 3.5), vec3(0.0, 0.0, 0.0), 35.0)
