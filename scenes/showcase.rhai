// Showcase: every primitive family, smooth blends, domain operations, materials, shadows, AO.
let gold   = phong(vec3(0.25, 0.2, 0.05), vec3(0.85, 0.65, 0.2), 0.9, 40.0);
let teal   = phong(vec3(0.05, 0.2, 0.2), vec3(0.1, 0.6, 0.6), 0.5, 20.0);
let coral  = phong(vec3(0.25, 0.08, 0.06), vec3(0.9, 0.35, 0.3), 0.6, 16.0);
let stone  = phong(vec3(0.18, 0.18, 0.2), vec3(0.55, 0.55, 0.6), 0.1, 4.0);
let chrome = normal_phong(1.0, 30.0);

// A blob: two spheres and a torus melted together.
let blob = sphere(0.6).translate(-0.35, 0.0, 0.0)
  .smooth_union(sphere(0.45).translate(0.45, 0.15, 0.0), 0.35)
  .smooth_union(torus(0.55, 0.12).rotate_x(0.5), 0.2)
  .translate(-2.2, 0.75, 0.0).material(coral);

// A twisted rounded box and a hollowed, carved sphere.
let twisted = round_box(vec3(0.35, 0.8, 0.35), 0.08).twist(1.4 + 0.3 * sin(t)).translate(0.0, 0.8, -0.4).material(gold);
let carved = sphere(0.7).shell(0.05).smooth_difference(box(1.0, 0.25, 1.0).rotate_z(0.3), 0.05)
  .translate(2.1, 0.75, 0.2).material(teal);

// Small things in a row: octahedron, cone, capsule, cylinder, ellipsoid, bent bar.
let row = octahedron(0.35).translate(-1.8, 0.35, 1.6)
  | cone(0.45, 0.7).translate(-0.9, 0.0, 1.7)
  | capsule(vec3(-0.25, 0.2, 1.6), vec3(0.25, 0.55, 1.9), 0.15)
  | cylinder(0.25, 0.3).translate(0.9, 0.3, 1.7)
  | ellipsoid(vec3(0.4, 0.25, 0.25)).translate(1.8, 0.25, 1.7);
let bar = box(0.9, 0.08, 0.08).bend(0.6).translate(0.0, 1.9, -0.4).material(chrome);

// A floor of repeated studs mirrored into a square pattern.
let studs = cylinder(0.08, 0.03).repeat(0.5, 0.0, 0.5).translate(0.0, -0.02, 0.0);
let floor = (plane(vec3(0.0, 1.0, 0.0), 0.0) | studs) & box(4.0, 1.0, 3.0).translate(0.0, -1.0, 0.0);

scene(blob | twisted | carved | row.material(stone) | bar | floor.material(stone))
  .camera(vec3(0.0, 3.2, 7.5), vec3(0.0, 0.6, 0.0), 38.0)
  .ambient(0.35)
  .light(vec3(4.0, 6.0, 5.0), 0.75)
  .light(vec3(-5.0, 3.0, 2.0), vec3(0.25, 0.3, 0.4))
  .background(vec3(0.05, 0.06, 0.09))
  .shadows(12.0)
  .ao(1.0)
  .march(#{ epsilon: 1e-4, max_dist: 40.0, max_steps: 400, normals: "tetra" })
