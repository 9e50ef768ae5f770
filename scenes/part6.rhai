// Ray Marching, Part 6 (the article's header picture): a CSG nut, (box ∩ sphere) minus three
// cylinders whose radius breathes, six orbiting balls, the whole scene turning about +Y,
// coloured by its normals (ka = kd = (N + 1) / 2, ks = 1, shininess 10).
let radius = 0.4 + 0.3 * (1.0 + sin(1.7 * t));
let cylinder_y = cylinder(radius, 1.0);
let cylinders = cylinder_y | cylinder_y.rotate_x(PI / 2.0) | cylinder_y.rotate_z(PI / 2.0);
let nut = (cube(0.9) & sphere(1.2)) - cylinders;

let offset = 1.4 + sin(1.7 * t);
let ball = sphere(0.3);
let balls = ball.translate(offset, 0.0, 0.0) | ball.translate(-offset, 0.0, 0.0)
          | ball.translate(0.0, offset, 0.0) | ball.translate(0.0, -offset, 0.0)
          | ball.translate(0.0, 0.0, offset) | ball.translate(0.0, 0.0, -offset);

scene((balls | nut).rotate_y(t / 2.0).material(normal_phong(1.0, 10.0)))
  .camera(vec3(8.0, 5.0 * sin(0.2 * t), 7.0), vec3(0.0, 0.0, 0.0), ARTICLE_FOV)
  .ambient(0.5)
  // The article does not print its light values in the text; these are the Shadertoy shaders':
  .light(vec3(4.0 * sin(t), 2.0, 4.0 * cos(t)), 0.4)
  .light(vec3(2.0 * sin(0.37 * t), 2.0 * cos(0.37 * t), 2.0), 0.4)
  .march(#{ max_steps: 255, epsilon: 1e-4, epsilon_mode: "absolute", min_dist: 0.0, max_dist: 100.0,
          omega: 1.0, normals: "central", normal_epsilon: 1e-4, step_cap: "miss", refine: false })
  // The article's settings. Bounds clipping and the cone pre-pass stay on (octomarch's defaults):
  // they skip empty space without changing the picture.
