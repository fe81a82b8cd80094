#version 450 core
// Where a spot's soft shadow can fall (lights.glsl): per tile of TILE x TILE texels of its
// centre shadow map, the nearest caster depth (/ far) in it; render/impl/ShadowPass.cpp
// spreads each over the tiles within its reach.
layout(local_size_x = 8, local_size_y = 8) in;
layout(r32f, binding = 0) uniform writeonly image2D uOut;
uniform sampler2D uDepth;  // the centre's map (raw, nearest)

void main() {
    ivec2 tile = ivec2(gl_GlobalInvocationID.xy);
    if (any(greaterThanEqual(tile, imageSize(uOut)))) return;
    float nearest = 1.0;
    ivec2 lo = tile * TILE, hi = min(lo + TILE, textureSize(uDepth, 0));
    for (int y = lo.y; y < hi.y; ++y)
        for (int x = lo.x; x < hi.x; ++x)
            nearest = min(nearest, texelFetch(uDepth, ivec2(x, y), 0).r);
    imageStore(uOut, tile, vec4(nearest));
}
