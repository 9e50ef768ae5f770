// Held out from the choice of the shadow estimator's constants: pillars, an arch and a torus on
// a floor slab, lit low from two sides, with soft penumbrae (k = 6) that cross each other.
let stone = phong(vec3(0.2, 0.2, 0.2), vec3(0.7, 0.68, 0.62), 0.2, 8.0);
let pillars = cylinder(0.12, 0.9).repeat(1.2, 0.0, 1.2).translate(0.0, 0.9, 0.0) & box(3.0, 2.0, 3.0);
let arch = torus(1.0, 0.15).rotate_x(1.5708).translate(0.0, 0.0, -2.0) & box(2.0, 2.0, 2.0).translate(0.0, 2.0, 0.0);
let ring = torus(0.5, 0.1).rotate_z(0.6).translate(1.8, 1.2, 1.8);
let slab = box(4.0, 0.1, 4.0).translate(0.0, -0.1, 0.0);
scene((pillars | arch | ring | slab).material(stone))
  .camera(vec3(5.0, 4.0, 6.0), vec3(0.0, 0.5, 0.0), 45.0)
  .ambient(0.25)
  .light(vec3(-6.0, 2.0, 1.0), 0.7)
  .light(vec3(3.0, 3.0, -6.0), 0.5)
  .shadows(6.0)
  .background(vec3(0.1, 0.1, 0.12))
