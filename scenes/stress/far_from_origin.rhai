// The article's nut 100 000 units from the origin, the camera beside it: camera-relative
// evaluation keeps f32 precision here (without it a float's spacing is ~0.008 at 1e5).
let cylinder_y = cylinder(0.5, 1.0);
let nut = (cube(0.9) & sphere(1.2)) - (cylinder_y | cylinder_y.rotate_x(PI / 2.0) | cylinder_y.rotate_z(PI / 2.0));
let at = vec3(100000.0, 0.0, 100000.0);
scene(nut.rotate_y(0.5).translate(at).material(normal_phong(1.0, 10.0)))
  .camera(at + vec3(4.0, 2.5, 3.5), at, 30.0)
  .light(at + vec3(4.0, 2.0, 4.0), 0.4)
  .light(at + vec3(-2.0, 2.0, 2.0), 0.4)
