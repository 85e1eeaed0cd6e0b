// The water plane shared by the reflection, ocean and caustics shaders (scene/water.py WATER_LEVEL).
const WATER_LEVEL: f32 = 0.0;
const OCEAN_TILE: f32 = 64.0;   // metres per tile of the FFT wave textures (scene/ocean_spectrum.py TILE)
