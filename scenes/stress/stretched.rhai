// Non-uniform scale 1000:1: a unit sphere stretched into a needle 2000 units long, crossing the
// view; the min-factor correction makes its distance a very loose bound.
scene(sphere(1.0).scale(1000.0, 1.0, 1.0).rotate_y(0.3).material(phong(0.2, vec3(0.5, 0.6, 0.9), 0.6, 20.0)))
  .camera(vec3(0.0, 3.0, 12.0), vec3(0.0, 0.0, 0.0), 45.0)
  .march(#{ max_dist: 500.0 })
