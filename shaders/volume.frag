#version 450 core
#include "lights.glsl"
#include "volume_common.glsl"
// The gel, front to back over the opaque meshes: emission-absorption with the lamps' single
// scattering (Beer-Lambert per step: dT = exp(-sigma_t h), in-scatter albedo * S * T (1 - dT),
// the form vdb_render integrates, S = sum_i E_i T_i V_i p(cos theta_i) precomputed per light
// voxel by inscatter.comp, its distance weight divided out per sample), gradient highlights
// (also per light voxel), stopping at the opaque depth, early ray termination, and the empty
// space before and after the gel skipped over the occupancy grid. The density comes from its
// records (volume_common.glsl), the light from textures.
uniform mat4 uWorldFromClip;
uniform vec3 uEye;
uniform mat3 uWorldRayFromNdc;  // camera axes scaled by tan(half fov)
uniform vec2 uViewport;
uniform sampler2D uOpaqueColor;
uniform sampler2D uOpaqueDepth;
uniform float uStep;  // voxels
uniform float uMinT;
uniform vec3 uAmbient;
uniform sampler3D uInScatter;  // from inscatter.comp, times inScatterWeight
uniform sampler3D uHighlight;  // from inscatter.comp (GEL_HIGHLIGHTS)
uniform int uAmbientCoaxial;
uniform vec3 uInterreflection;  // irradiance from every direction (render/Interreflection.h)

layout(location = 0) out vec4 outColor;
// The samples taken (counted with RenderSettings::countSamples) and the gel's own transmittance
// in front of the opaque surface (the gel's label, Renderer::labels).
layout(location = 1) out vec2 outMarch;

vec3 worldAt(vec2 pixel, float depth) {
    vec4 clip = vec4(pixel / uViewport * 2.0 - 1.0, depth * 2.0 - 1.0, 1.0);
    vec4 w = uWorldFromClip * clip;
    return w.xyz / w.w;
}

// The ray's constants for marchPair, set once in main.
vec3 oIdx, dIdx;       // the ray in index space, per mm from the eye
vec3 oTex, dTex;       // the same in texture coordinates
vec3 sigmaT, albedo;   // per mm per unit density; sigma_s / sigma_t
float sigmaTMean;      // sigma_t's mean over the channels
vec3 ambient;          // the in-scatter of the microscope's and the globe's light
float w0, w1, w2;      // the first spot's inScatterWeight along the ray: w0 + s (w1 + s w2)
float voxelsPerMm;
float cutoff, minT;    // uCutoff and uMinT, read once per ray
bool anyLamp;          // uLightCount > 0

// The lamps' light at t along the ray: the in-scatter, and the highlight (GEL_HIGHLIGHTS).
void lampsAt(float t, out vec4 lamps, out vec3 highlight) {
    lamps = anyLamp ? textureLod(uInScatter, oTex + dTex * t, 0.0) : vec4(0.0);
#if GEL_HIGHLIGHTS == 2
    // One lamp: the highlight's channels sum to alpha, in the in-scatter's colour
    // (inscatter.comp). Its size is interpolated as itself, not as a product.
    highlight = lamps.rgb * (lamps.a / max(lamps.r + lamps.g + lamps.b, 1e-30));
#elif GEL_HIGHLIGHTS == 1
    highlight = textureLod(uHighlight, oTex + dTex * t, 0.0).rgb;
#else
    highlight = vec3(0.0);
#endif
}

// One pair of segments, [a, b] and [b, c] (each possibly empty), lit by the lamps' light
// fetched once for both (lampsAt): Beer-Lambert per segment, dT = exp(-sigma_t rho h), the
// in-scatter albedo S T (1 - dT). With one S for the pair, the two segments' sum
// S T (1 - dT_A) + S T dT_A (1 - dT_B) is S T (1 - dT_A dT_B): one exp per channel a pair.
void marchPair(float a, float b, float c, vec4 lamps, vec3 highlight, inout vec3 T,
               inout vec3 L, inout float samples) {
    float hA = b - a, hB = c - b;
    float sA = a + 0.5 * hA, sB = b + 0.5 * hB;
    float rhoA = densityInGrid(oIdx + dIdx * sA), rhoB = densityInGrid(oIdx + dIdx * sB);
    samples += (hA > 0.0 ? 1.0 : 0.0) + (hB > 0.0 ? 1.0 : 0.0);
    // Under the cutoff a sample adds nothing: a mask, not a branch (llvmpipe would run the
    // rest for the group of pixels anyway).
    float tauA = rhoA >= cutoff ? rhoA * hA : 0.0, tauB = rhoB >= cutoff ? rhoB * hB : 0.0;
    // The distance weight w at each segment's middle varies within a pair near the lamp: the
    // pair's S takes the mean of 1 / w weighted by the segments' optical depths, the two
    // segments' sum to first order in them (a sample at a point lamp adds nothing).
    float wA = max(w0 + sA * (w1 + sA * w2), 1e-12), wB = max(w0 + sB * (w1 + sB * w2), 1e-12);
    float invW = (tauA * wB + tauB * wA) / (wA * wB * max(tauA + tauB, 1e-30));
    vec3 S = albedo * (ambient + lamps.rgb * invW);
    vec3 dT = exp(-sigmaT * (tauA + tauB));
#if GEL_HIGHLIGHTS
    // llvmpipe runs both sides of every branch under a mask, so optional work is compiled in
    // or out rather than skipped at run time.
    // The highlight is added per segment, the second one seen through the first: its
    // attenuation in one channel, by the mean sigma_t (exact for a grey gel), one exp.
    float hlA = rhoA >= cutoff ? min(hA * voxelsPerMm, 1.0) : 0.0;
    float hlB = rhoB >= cutoff ? min(hB * voxelsPerMm, 1.0) : 0.0;
    L += T * highlight * (hlA + exp(-sigmaTMean * tauA) * hlB);
#endif
    L += T * S * (1.0 - dT);
    T *= dT;
}

void main() {
    ivec2 pix = ivec2(gl_FragCoord.xy);
    vec4 opaque = texelFetch(uOpaqueColor, pix, 0);
    float depth = texelFetch(uOpaqueDepth, pix, 0).r;
    outMarch = vec2(0.0, 1.0);
    if (uHasVolume == 0) {
        outColor = opaque;
        return;
    }
    // From the camera's axes, not by unprojecting the far plane (which may be at 1e30).
    vec2 ndc = gl_FragCoord.xy / uViewport * 2.0 - 1.0;
    vec3 dir = normalize(uWorldRayFromNdc * vec3(ndc, -1.0));
    float tOpaque = depth < 1.0 ? length(worldAt(gl_FragCoord.xy, depth) - uEye) : 1e30;

    // March in index space; t is the world distance (mm) from the eye.
    oIdx = (uIndexFromWorld * vec4(uEye, 1.0)).xyz;
    dIdx = mat3(uIndexFromWorld) * dir;  // voxels per mm along the ray
    voxelsPerMm = length(dIdx);
    vec3 invD = 1.0 / dIdx;
    float tNear, tFar;
    if (!boxInterval(oIdx, dIdx, tNear, tFar)) {
        outColor = opaque;
        return;
    }
    tNear = max(tNear, 0.0);
    tFar = min(tFar, tOpaque);
    // llvmpipe reads a uniform where it is used, inside the loop too, as a load per lane
    // under the lanes' mask; a value computed from the ray stays in a register. Densities and
    // transmittances are at least 0, so a max with a negative number changes no comparison.
    cutoff = max(uCutoff, -1.0 - tNear);
    minT = max(uMinT, -1.0 - tNear);
    // The block is at least 1 voxel, the grid at least 1 block (and -2 <= int(-1 - min(tNear,
    // 1)) <= -1).
    Occupancy occ = Occupancy(max(uOccBlock, -1.0 - tNear),
                              max(uOccDims - 1, ivec3(-1.0 - min(tNear, 1.0))), cutoff);
    anyLamp = uLightCount > 0;
    float dt = uStep / voxelsPerMm;
    // Attenuation as the light rays' (lightvolume.comp); the in-scatter stays sigma_s S.
    sigmaT = uAbsorption + uScattering * (1.0 - uForwardShare);
    albedo = uScattering / max(sigmaT, vec3(1e-20));
    sigmaTMean = (sigmaT.r + sigmaT.g + sigmaT.b) / 3.0;
    // The microscope's light: coaxial, it travels along the rays, so reaches the camera
    // scattered straight back (cos theta = -1); otherwise an isotropic radiance.
    ambient = uAmbientCoaxial != 0 ? uAmbient * (uPhaseScale * phaseHG(uAnisotropy, -1.0))
                                   : uAmbient;
    // The globe's interreflected light: a radiance E / pi from every direction, which any phase
    // function scatters unchanged.
    ambient += uPhaseScale * INV_PI * uInterreflection;

    // inScatterWeight along the ray: a quadratic in the distance s from the eye,
    // |eye + s dir - lamp|^2 + R^2 = w0 + s (w1 + s) (1 without a spot in the first slot).
    bool weighted = anyLamp && uLightType[0] == LIGHT_SPOT;
    vec3 lampToEye = uEye - uLightPos[0];
    w0 = weighted ? dot(lampToEye, lampToEye) + uLightSourceRadius[0] * uLightSourceRadius[0]
                  : 1.0;
    w1 = weighted ? 2.0 * dot(dir, lampToEye) : 0.0;
    w2 = weighted ? 1.0 : 0.0;

    // Segments end on multiples k dt of the distance from the eye (samples stay put as the
    // box or the opaque depth moves), four to an iteration: quad q spans [4q dt, (4q + 4) dt],
    // the density at the middle of each segment, the lamps' light once per pair of segments,
    // at (2j + 1) dt (the light volumes hold at most RenderSettings::lightVolumeMaxDim voxels
    // a side, half the density's resolution for a 128^3 grid, so one fetch per light voxel),
    // wherever the march enters or leaves the pair, so that skipping empty blocks moves no
    // light sample. The segments are clipped to [t, tFar] (the box, the opaque surface, where
    // a skip ended), so their lengths add up exactly (a segment clipped to nothing adds
    // nothing); q counts, so rounding cannot stall the loop. The light's distance weight is
    // divided out at each segment's middle. The density is read in index space, the light in
    // texture coordinates.
    oTex = texFromIndex(oIdx);
    dTex = dIdx / uDims;
    vec3 T = vec3(1.0);
    vec3 L = vec3(0.0);
    float samples = 0.0;
    float t = tNear;
    float q = floor(tNear / (4.0 * dt));
    // Every sample of a quad lies within two steps of its middle, and the occupancy grid's
    // maximum takes in two steps and a voxel around each block (render/Renderer.cpp): a quad
    // whose middle lies in a block under the cutoff adds nothing. So the march starts at the
    // first quad whose block holds gel and ends with the last, skipping whole blocks before
    // and after. Between them it marches every quad: testing each quad against the grid cost
    // more than the stretches of clear gel it let the march skip.
    while (t < tFar) {
        vec3 pMid = oIdx + dIdx * ((4.0 * q + 2.0) * dt);
        if (blockOccupied(occ, pMid)) break;
        t = max(skipEmptyBlock(occ, oIdx, invD, pMid), min((4.0 * q + 4.0) * dt, tFar));
        q = max(q + 1.0, floor(t / (4.0 * dt)));
    }
    // From the far end: the quads whose middles lie in the empty block holding the last
    // one's middle all add nothing; the march ends before the first of them.
    float qLast = floor(tFar / (4.0 * dt));
    while (qLast >= q && t < tFar) {
        vec3 pMid = oIdx + dIdx * ((4.0 * qLast + 2.0) * dt);
        if (blockOccupied(occ, pMid)) break;
        float kMin = min(ceil((enterBlock(occ, oIdx, invD, pMid) / dt - 2.0) / 4.0), qLast);
        tFar = min(tFar, 4.0 * kMin * dt);
        qLast = kMin - 1.0;
    }
    while (t < tFar) {
        float t0 = 4.0 * q * dt;
        q += 1.0;
        float tStart = t;
        t = min(t0 + 4.0 * dt, tFar);
        float c1 = clamp(t0 + dt, tStart, t), c2 = clamp(t0 + 2.0 * dt, tStart, t),
              c3 = clamp(t0 + 3.0 * dt, tStart, t);
        // Both pairs' light first: each lookup is a call in llvmpipe, which saves the march's
        // state around it; two calls back to back save it once.
        vec4 lamps1, lamps2;
        vec3 highlight1, highlight2;
        lampsAt(t0 + dt, lamps1, highlight1);
        lampsAt(t0 + 3.0 * dt, lamps2, highlight2);
        marchPair(tStart, c1, c2, lamps1, highlight1, T, L, samples);
        marchPair(c2, c3, t, lamps2, highlight2, T, L, samples);
        if (all(lessThan(T, vec3(minT)))) break;
    }
    float transmittance = (T.r + T.g + T.b) / 3.0;
    outColor = vec4(L + T * opaque.rgb, 1.0 - transmittance * (1.0 - opaque.a));
    outMarch = vec2(samples, transmittance);
}
