// A planet of radius 10 000 under a camera two units above its surface, looking at the horizon.
let planet = sphere(10000.0).translate(0.0, -10000.0, 0.0).material(phong(0.2, vec3(0.3, 0.5, 0.3), 0.1, 4.0));
let rock = octahedron(0.5).translate(0.0, 0.3, -8.0).material(phong(0.2, vec3(0.6, 0.5, 0.4), 0.3, 8.0));
scene(planet | rock)
  .camera(vec3(0.0, 2.0, 0.0), vec3(0.0, 1.5, -20.0), 50.0)
  .light(vec3(100.0, 300.0, 100.0), 1.0)
  .background(vec3(0.4, 0.6, 0.9))
  .march(#{ max_dist: 1000.0 })
