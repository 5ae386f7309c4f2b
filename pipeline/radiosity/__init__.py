"""Course §6's global model: radiosity, Lambertian patches exchanging light (docs/radiosity.md).

`solve` (progressive refinement, form factors by hemicubes drawn with the rasterizer, by rays to the
patches or by stochastic rays from them),
`display` (the solution seen by the rasterizer from any camera), `lightmap` and `bake` (light maps
for the course's §9.3 combination, in recipes, Blender and USD)."""
