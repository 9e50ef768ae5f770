// A floor seen at a grazing angle all the way to the horizon: rays skim the plane for hundreds
// of units, the worst case for step counts.
let floor = plane(vec3(0, 1, 0), 0.0).material(phong(0.2, vec3(0.6, 0.6, 0.55), 0.2, 8.0));
let post = cylinder(0.2, 1.0).translate(0.0, 1.0, -6.0);
scene(floor | post)
  .camera(vec3(0.0, 0.25, 4.0), vec3(0.0, 0.2, -10.0), 45.0)
  .background(vec3(0.5, 0.6, 0.8))
  .march(#{ max_dist: 1000.0 })
