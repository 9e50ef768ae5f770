// A sphere hollowed to a shell one thousandth of its radius thick, cut open so rays graze the
// thin rim and look inside.
let shell = sphere(1.0).shell(0.0005) - box(1.5, 1.5, 1.5).translate(0.0, 0.0, 1.7);
scene(shell.material(normal_phong(0.5, 20.0)))
  .camera(vec3(1.2, 0.9, 3.2), vec3(0.0, 0.0, 0.0), 35.0)
