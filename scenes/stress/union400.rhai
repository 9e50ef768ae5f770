// A 400-node union built in a loop: a spiral of spheres.
let u = sphere(0.12);
for i in 1..400 {
  let a = i * 0.157;
  let r = 0.3 + i * 0.006;
  u = u | sphere(0.05 + i * 0.0002).translate(r * cos(a), i * 0.004 - 0.8, r * sin(a));
}
scene(u.material(normal_phong(0.8, 16.0)))
  .camera(vec3(3.0, 1.5, 3.0), vec3(0.0, 0.0, 0.0), 40.0)
