#version 450 core
#include "lights.glsl"
#include "volume_common.glsl"
// Opaque meshes under the lamps, with soft shadows from the shadow maps of points of each
// lamp's disc (lights.glsl), dimmed by the gel's transmittance towards each lamp (from the
// light volume). The BRDF is Lambert plus a
// normalised Blinn-Phong lobe, f = albedo / pi + ks (n + 8) / (8 pi) (n.h)^n (Akenine-Moller,
// Haines and Hoffman, Real-Time Rendering, 3rd ed., section 7.6): reflected radiance
// L = f E (n.l) for irradiance E, energy-conserving for albedo + ks <= 1.
in vec3 vWorld;
in vec3 vNormal;
in vec3 vObject;
in vec2 vUv;

uniform vec3 uEye;
uniform vec3 uBaseColor;
uniform float uSpecular;
uniform float uShininess;
uniform int uHasTexture;
uniform int uAboutPole;
uniform vec3 uPoleAxis;
uniform vec3 uPoleRight;
uniform vec3 uPoleUp;
uniform float uPoleMaxAngle;
uniform sampler2D uTexture;
uniform vec3 uAmbient;
uniform int uAmbientCoaxial;
uniform vec3 uInterreflection;  // irradiance from every direction (render/Interreflection.h)

layout(location = 0) out vec4 outColor;
#ifdef VISIBILITY_OUT
// The first light's visibility past the shadow casters, for the label pass (a frame rendered
// with labels): the value that shades the surface, so the labels' shadow is the rendered one.
layout(location = 1) out vec4 outVisibility;
#endif

vec3 gelTransmittance(int i, vec3 p) {
    if (uHasVolume == 0) return vec3(1.0);
    vec3 pIdx = (uIndexFromWorld * vec4(p, 1.0)).xyz;
    return textureLod(uLightVolume[i], texFromIndex(pIdx), 0.0).rgb;
}

// Texture coordinates about the pole (render::TextureMapping::AboutPole): azimuthal
// equidistant, the angle from the pole mapped linearly to the radius (render::aboutPoleUv on
// the CPU).
vec2 uvAboutPole(vec3 objectPos) {
    vec3 n = normalize(objectPos);
    float rho = acos(clamp(dot(n, uPoleAxis), -1.0, 1.0));
    vec2 t = vec2(dot(n, uPoleRight), dot(n, uPoleUp));
    float len = length(t);
    vec2 dir = len > 1e-7 ? t / len : vec2(0.0);
    return vec2(0.5) + 0.5 * (rho / uPoleMaxAngle) * dir;
}

// `visibility0`: the first light's visibility, where VISIBILITY_OUT computed it already.
vec3 lightContribution(int i, vec3 n, vec3 v, vec3 albedo, float visibility0) {
    vec3 l;
    vec3 e = lightIncident(i, vWorld, l);
    float nl = dot(n, l);
    if (nl <= 0.0 || max(e.r, max(e.g, e.b)) <= 0.0) return vec3(0.0);
#ifdef VISIBILITY_OUT
    float visibility = i == 0 ? visibility0 : meshVisibility(i, vWorld, n, true);
#else
    float visibility = meshVisibility(i, vWorld, n, true);
#endif
    vec3 lit = e * visibility * gelTransmittance(i, vWorld);
    vec3 h = normalize(l + v);
    float spec = uSpecular * (uShininess + 8.0) * (0.125 * INV_PI) * pow(max(dot(n, h), 0.0), uShininess);
    return lit * nl * (albedo * INV_PI + vec3(spec));
}

void main() {
    vec3 n = normalize(vNormal);
    vec3 v = normalize(uEye - vWorld);
    if (dot(n, v) < 0.0) n = -n;  // two-sided: the globe is seen from inside
    vec3 albedo = uBaseColor;
    if (uHasTexture != 0) {
        // Explicit lod 0: derivatives of the pole mapping jump at its seam.
        vec2 uv = uAboutPole != 0 ? uvAboutPole(vObject) : vUv;
        albedo = uAboutPole != 0 ? textureLod(uTexture, uv, 0.0).rgb
                                 : albedo * texture(uTexture, uv).rgb;
    }

    // The microscope's light: coaxial, an irradiance along the view (Lambert); otherwise a
    // uniform radiance from every direction, which a Lambertian surface reflects as albedo times
    // that radiance.
    vec3 color = uAmbientCoaxial != 0 ? albedo * INV_PI * uAmbient * max(dot(n, v), 0.0)
                                      : albedo * uAmbient;
    color += albedo * INV_PI * uInterreflection;
    float visibility0 = 1.0;
#ifdef VISIBILITY_OUT
    // Once for the shading and the label pass.
#if LIGHT_COUNT > 0
    visibility0 = meshVisibility(0, vWorld, n, true);
#endif
    outVisibility = vec4(visibility0, 0.0, 0.0, 1.0);
#endif
    // Constant light indices (see lightvolume.comp), and one program per number of lights
    // (LIGHT_COUNT): llvmpipe would run a branch on the count for every fragment.
#if LIGHT_COUNT > 0
    color += lightContribution(0, n, v, albedo, visibility0);
#endif
#if LIGHT_COUNT > 1
    color += lightContribution(1, n, v, albedo, visibility0);
#endif
#if LIGHT_COUNT > 2
    color += lightContribution(2, n, v, albedo, visibility0);
#endif
    outColor = vec4(color, 1.0);
}
