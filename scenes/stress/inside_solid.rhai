// The camera sits inside a solid box: every ray starts inside and hits at once.
scene(box(5.0, 5.0, 5.0).material(unlit(vec3(0.2, 0.8, 0.3))) | sphere(1.0).translate(0.0, 0.0, -3.0))
  .camera(vec3(0.0, 0.0, 2.0), vec3(0.0, 0.0, 0.0), 50.0)
