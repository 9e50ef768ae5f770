// Twist and bend: a twisted bar and a bent slab, warps whose correction is a local bound.
let bar = box(0.3, 1.5, 0.15).twist(2.0).translate(-1.0, 0.0, 0.0);
let slab = box(1.2, 0.08, 0.4).bend(0.9).translate(1.0, 0.0, 0.0);
scene((bar | slab).material(normal_phong(0.7, 16.0)))
  .camera(vec3(0.0, 1.5, 5.0), vec3(0.0, 0.0, 0.0), 40.0)
