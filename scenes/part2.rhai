// Ray Marching, Part 2: the unit sphere with normals from the gradient and Phong lighting
// from two moving lights (ka = 0.2, kd = (0.7, 0.2, 0.2), ks = 1, shininess 10).
let material = phong(0.2, vec3(0.7, 0.2, 0.2), 1.0, 10.0);
scene(sphere(1.0).material(material))
  .camera(vec3(0.0, 0.0, 5.0), vec3(0.0, 0.0, 0.0), ARTICLE_FOV)
  .ambient(0.5)
  // The article does not print its light values in the text; these are the Shadertoy shaders':
  .light(vec3(4.0 * sin(t), 2.0, 4.0 * cos(t)), 0.4)
  .light(vec3(2.0 * sin(0.37 * t), 2.0 * cos(0.37 * t), 2.0), 0.4)
  .march(#{ max_steps: 255, epsilon: 1e-4, epsilon_mode: "absolute", min_dist: 0.0, max_dist: 100.0,
          omega: 1.0, normals: "central", normal_epsilon: 1e-4, step_cap: "miss", refine: false })
  // The article's settings. Bounds clipping and the cone pre-pass stay on (octomarch's defaults):
  // they skip empty space without changing the picture.
