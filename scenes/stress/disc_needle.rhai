// A disc (a sphere squashed 1000:1) beside a needle (stretched 1000:1), seen at an angle: the
// min-factor bound of non-uniform scales makes steps tiny near both rims.
let disc = sphere(1.0).scale(2.0, 0.001, 2.0).material(phong(0.2, vec3(0.8, 0.5, 0.3), 0.4, 16.0));
let needle = sphere(1.0).scale(0.002, 2.0, 0.002).translate(2.6, 0.5, 0.0).material(phong(0.2, vec3(0.3, 0.6, 0.8), 0.4, 16.0));
scene(disc | needle)
  .camera(vec3(1.5, 2.2, 6.0), vec3(0.6, 0.0, 0.0), 40.0)
  .light(vec3(4.0, 6.0, 5.0), 0.8)
