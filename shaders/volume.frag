#version 450 core
#include "lights.glsl"
#include "volume_common.glsl"
// The gel, front to back over the opaque meshes: emission-absorption with the lamps' single
// scattering (Beer-Lambert per step: dT = exp(-sigma_t h), in-scatter albedo * S * T (1 - dT),
// the form vdb_render integrates, S = sum_i E_i T_i V_i p(cos theta_i) precomputed per light
// voxel by inscatter.comp, its distance weight divided out per sample), gradient highlights
// (also per light voxel), stopping at the opaque depth, early ray termination and empty-space
// skipping over the occupancy grid.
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
    vec3 o = (uIndexFromWorld * vec4(uEye, 1.0)).xyz;
    vec3 d = mat3(uIndexFromWorld) * dir;  // voxels per mm along the ray
    float voxelsPerMm = length(d);
    vec3 invD = 1.0 / d;
    float tNear, tFar;
    if (!boxInterval(o, d, tNear, tFar)) {
        outColor = opaque;
        return;
    }
    tNear = max(tNear, 0.0);
    tFar = min(tFar, tOpaque);
    float dt = uStep / voxelsPerMm;
    // Attenuation as the light rays' (lightvolume.comp); the in-scatter stays sigma_s S.
    vec3 sigmaT = uAbsorption + uScattering * (1.0 - uForwardShare);
    vec3 albedo = uScattering / max(sigmaT, vec3(1e-20));
    // The microscope's light: coaxial, it travels along the rays, so reaches the camera
    // scattered straight back (cos theta = -1); otherwise an isotropic radiance.
    vec3 ambient = uAmbientCoaxial != 0
                       ? uAmbient * (uPhaseScale * phaseHG(uAnisotropy, -1.0))
                       : uAmbient;
    // The globe's interreflected light: a radiance E / pi from every direction, which any phase
    // function scatters unchanged.
    ambient += uPhaseScale * INV_PI * uInterreflection;

    // inScatterWeight along the ray: a quadratic in the distance s from the eye,
    // |eye + s dir - lamp|^2 + R^2 = w0 + s (w1 + s) (1 without a spot in the first slot).
    bool weighted = uLightCount > 0 && uLightType[0] == LIGHT_SPOT;
    vec3 lampToEye = uEye - uLightPos[0];
    float w0 = weighted ? dot(lampToEye, lampToEye) + uLightSourceRadius[0] * uLightSourceRadius[0]
                        : 1.0;
    float w1 = weighted ? 2.0 * dot(dir, lampToEye) : 0.0;
    float w2 = weighted ? 1.0 : 0.0;

    vec3 T = vec3(1.0);
    vec3 L = vec3(0.0);
    float samples = 0.0;
    // Segments end on multiples k dt of the distance from the eye (samples stay put as the
    // box or the opaque depth moves), two at a time: pair j spans [2j dt, (2j + 2) dt], the
    // density at the middle of each half, the lamps' light (which the light volumes hold at
    // most RenderSettings::lightVolumeMaxDim voxels a side, half the density's resolution for
    // a 128^3 grid, so one fetch per two steps) once, at 2j dt + dt, wherever the march
    // enters or leaves the pair, so that skipping empty blocks moves no light sample. The
    // first and last segments are clipped to the box and the opaque surface, so their lengths
    // add up exactly (a segment clipped to nothing adds nothing); j counts, so rounding cannot
    // stall the loop. The light's distance weight is divided out at each segment's middle.
    float t = tNear;
    float j = floor(tNear / (2.0 * dt));
    while (t < tFar) {
        float tMid = (2.0 * j + 1.0) * dt;
        float tA = clamp(tMid, t, tFar), tB = min(tMid + dt, tFar);
        j += 1.0;
        float hA = tA - t, hB = tB - tA;
        float sA = t + 0.5 * hA, sB = tA + 0.5 * hB;
        vec3 pA = o + d * sA, pB = o + d * sB, pLight = o + d * tMid;
        // Both samples lie within a step of the pair's middle, and the occupancy grid's
        // maximum takes in a step and a voxel around each block (render/Renderer.cpp): below
        // the cutoff there, neither sample adds anything.
        if (!blockOccupied(pLight)) {
            t = max(skipEmptyBlock(o, invD, pLight), tB);
            j = max(j, floor(t / (2.0 * dt)));
            continue;
        }
        t = tB;
        float rhoA = densityAt(pA), rhoB = densityAt(pB);
        samples += (hA > 0.0 ? 1.0 : 0.0) + (hB > 0.0 ? 1.0 : 0.0);
        // Under the cutoff a sample adds nothing: a mask, not a branch (llvmpipe would run
        // the rest for the group of pixels anyway).
        float onA = rhoA >= uCutoff ? 1.0 : 0.0, onB = rhoB >= uCutoff ? 1.0 : 0.0;
        vec3 dTA = exp(-sigmaT * (rhoA * hA * onA)), dTB = exp(-sigmaT * (rhoB * hB * onB));
        vec3 lamps = uLightCount > 0 ? textureLod(uInScatter, texFromIndex(pLight), 0.0).rgb
                                     : vec3(0.0);
        vec3 inScatterA = ambient + lamps / (w0 + sA * (w1 + sA * w2));
        vec3 inScatterB = ambient + lamps / (w0 + sB * (w1 + sB * w2));
        vec3 highlightA = vec3(0.0), highlightB = vec3(0.0);
#if GEL_HIGHLIGHTS
        // llvmpipe runs both sides of every branch under a mask, so optional work is compiled
        // in or out rather than skipped at run time.
        vec3 highlight = textureLod(uHighlight, texFromIndex(pLight), 0.0).rgb;
        highlightA = highlight * (min(hA * voxelsPerMm, 1.0) * onA);
        highlightB = highlight * (min(hB * voxelsPerMm, 1.0) * onB);
#endif
        L += T * (albedo * inScatterA * (vec3(1.0) - dTA) + highlightA);
        T *= dTA;
        L += T * (albedo * inScatterB * (vec3(1.0) - dTB) + highlightB);
        T *= dTB;
        if (max(T.r, max(T.g, T.b)) < uMinT) break;
    }
    float transmittance = (T.r + T.g + T.b) / 3.0;
    outColor = vec4(L + T * opaque.rgb, 1.0 - transmittance * (1.0 - opaque.a));
    outMarch = vec2(samples, transmittance);
}
