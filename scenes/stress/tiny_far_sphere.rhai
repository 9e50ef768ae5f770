// A 1 cm sphere 80 units away, seen through a 1-degree lens: a few pixels across.
scene(sphere(0.01).translate(0.0, 0.0, -80.0).material(phong(0.3, vec3(0.9, 0.4, 0.2), 0.5, 16.0)))
  .camera(vec3(0.0, 0.0, 0.0), vec3(0.0, 0.0, -1.0), 1.0)
  .light(vec3(5.0, 5.0, -70.0), 1.0)
