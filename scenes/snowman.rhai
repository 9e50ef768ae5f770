// A snowman: smooth-blended spheres, a cone nose, a ground plane, two lights, shadows, AO.
let snow = phong(vec3(0.3, 0.3, 0.33), vec3(0.9, 0.9, 0.95), 0.3, 16.0);
let coal = phong(vec3(0.02, 0.02, 0.02), vec3(0.05, 0.05, 0.05), 0.5, 32.0);
let carrot = phong(vec3(0.3, 0.1, 0.0), vec3(0.95, 0.45, 0.1), 0.2, 8.0);
let body = sphere(1.0).translate(0.0, 1.0, 0.0)
  .smooth_union(sphere(0.7).translate(0.0, 2.2, 0.0), 0.25)
  .smooth_union(sphere(0.45).translate(0.0, 3.1, 0.0), 0.15)
  .material(snow);
let eyes = (sphere(0.06).translate(-0.16, 3.2, 0.4) | sphere(0.06).translate(0.16, 3.2, 0.4)).material(coal);
let nose = cone(0.08, 0.5).rotate_x(1.5708).translate(0.0, 3.1, 0.4).material(carrot);
let ground = plane(vec3(0.0, 1.0, 0.0), 0.0).material(snow);
scene(body | eyes | nose | ground)
  .camera(vec3(3.0, 3.0, 7.0), vec3(0.0, 1.5, 0.0), 40.0)
  .ambient(0.3)
  .light(vec3(-4.0, 5.0, 3.0), 0.8)
  .light(vec3(5.0, 3.0, 4.0), 0.3)
  .shadows(16.0)
  .ao(1.0)
  .fog(vec3(0.6, 0.7, 0.8), 0.02)
  .background(vec3(0.6, 0.7, 0.8))
