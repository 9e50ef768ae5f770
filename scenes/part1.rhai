// Ray Marching, Part 1: the unit sphere, flat red wherever a ray hits it; no lighting.
// ARTICLE_FOV (23.40184 degrees) is the true vertical field of view of the article's
// rayDirection(45.0, ...), which divides by tan(45/2) the full image height.
scene(sphere(1.0).material(unlit(vec3(1.0, 0.0, 0.0))))
  .camera(vec3(0.0, 0.0, 5.0), vec3(0.0, 0.0, 0.0), ARTICLE_FOV)
  .march(#{ max_steps: 255, epsilon: 1e-4, epsilon_mode: "absolute", min_dist: 0.0, max_dist: 100.0,
          omega: 1.0, normals: "central", normal_epsilon: 1e-4, step_cap: "miss", refine: false })
  // The article's settings. Bounds clipping and the cone pre-pass stay on (octomarch's defaults):
  // they skip empty space without changing the picture.
