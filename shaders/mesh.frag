#version 450 core
#include "lights.glsl"
#include "volume_common.glsl"
// Opaque meshes under the lamps, with PCSS shadows from the shadow map and dimmed by the gel's
// transmittance towards each lamp (from the light volume). The BRDF is Lambert plus a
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
uniform int uFundus;
uniform vec3 uFundusAxis;
uniform int uHasTexture;
uniform sampler2D uTexture;
uniform vec3 uAmbient;
uniform int uAmbientCoaxial;

layout(location = 0) out vec4 outColor;

vec3 gelTransmittance(int i, vec3 p) {
    if (uHasVolume == 0) return vec3(1.0);
    vec3 pIdx = (uIndexFromWorld * vec4(p, 1.0)).xyz;
    return textureLod(uLightVolume[i], texFromIndex(pIdx), 0.0).rgb;
}

// Distance (radians on the unit sphere) from the direction n to the great-circle-ish curve
// of one vessel arcade leaving the disc; vessels thin out away from the disc.
float vesselMask(vec3 n, vec3 disc, vec3 fovea) {
    vec3 toFovea = normalize(fovea - disc * dot(fovea, disc));
    vec3 side = cross(disc, toFovea);
    float r = acos(clamp(dot(n, disc), -1.0, 1.0));  // angular distance from the disc centre
    vec3 t = normalize(n - disc * dot(n, disc) + 1e-6 * side);
    float phi = atan(dot(t, side), dot(t, toFovea));
    float mask = 0.0;
    // Four arcades (superior/inferior temporal and nasal) curving around the macula, plus
    // their branches; angles in radians.
    const float base[6] = float[6](0.9, -0.9, 2.4, -2.4, 1.5, -1.6);
    const float bend[6] = float[6](-1.1, 1.1, 0.3, -0.3, -0.5, 0.5);
    for (int v = 0; v < 6; ++v) {
        float target = base[v] + bend[v] * r + 0.05 * sin(r * 40.0 + float(v));
        float dphi = abs(mod(phi - target + 3.14159265, 6.2831853) - 3.14159265);
        float width = mix(0.012, 0.004, clamp(r / 1.2, 0.0, 1.0)) / max(sin(r), 0.05);
        mask = max(mask, (1.0 - smoothstep(0.5 * width, width, dphi)) * step(0.07, r) *
                             (1.0 - smoothstep(1.0, 1.4, r)));
    }
    return mask;
}

vec3 fundusColor(vec3 objectPos) {
    vec3 n = normalize(objectPos);
    vec3 fovea = normalize(uFundusAxis);
    // The disc lies about 15 degrees nasal (+x) of the fovea.
    vec3 nasal = normalize(vec3(1.0, 0.0, 0.0) - fovea * dot(vec3(1.0, 0.0, 0.0), fovea) +
                           vec3(0.0, 1e-4, 0.0));
    vec3 disc = normalize(cos(0.26) * fovea + sin(0.26) * nasal);
    vec3 color = vec3(0.75, 0.28, 0.12);  // choroidal orange-red
    float aMac = acos(clamp(dot(n, fovea), -1.0, 1.0));
    color *= mix(0.55, 1.0, smoothstep(0.02, 0.12, aMac));  // darker macula, fovea
    float v = vesselMask(n, disc, fovea);
    color = mix(color, vec3(0.45, 0.05, 0.04), 0.8 * v);
    float aDisc = acos(clamp(dot(n, disc), -1.0, 1.0));
    float discMask = 1.0 - smoothstep(0.06, 0.075, aDisc);
    vec3 discColor = mix(vec3(0.95, 0.75, 0.5), vec3(1.0, 0.92, 0.75),
                         1.0 - smoothstep(0.0, 0.035, aDisc));  // pale cup
    return mix(color, discColor, discMask);
}

vec3 lightContribution(int i, vec3 n, vec3 v, vec3 albedo) {
    vec3 l;
    vec3 e = lightIncident(i, vWorld, l);
    float nl = dot(n, l);
    if (nl <= 0.0 || max(e.r, max(e.g, e.b)) <= 0.0) return vec3(0.0);
    vec3 lit = e * meshVisibility(i, vWorld, n, true) * gelTransmittance(i, vWorld);
    vec3 h = normalize(l + v);
    float spec = uSpecular * (uShininess + 8.0) * (0.125 * INV_PI) * pow(max(dot(n, h), 0.0), uShininess);
    return lit * nl * (albedo * INV_PI + vec3(spec));
}

void main() {
    vec3 n = normalize(vNormal);
    vec3 v = normalize(uEye - vWorld);
    if (dot(n, v) < 0.0) n = -n;  // two-sided: the globe is seen from inside
    vec3 albedo = uBaseColor;
    if (uFundus != 0) albedo = fundusColor(vObject);
    if (uHasTexture != 0) albedo *= texture(uTexture, vUv).rgb;

    // The microscope's light: coaxial, an irradiance along the view (Lambert); otherwise a
    // uniform radiance from every direction, which a Lambertian surface reflects as albedo times
    // that radiance.
    vec3 color = uAmbientCoaxial != 0 ? albedo * INV_PI * uAmbient * max(dot(n, v), 0.0)
                                      : albedo * uAmbient;
    // Constant light indices: see lightvolume.comp.
    if (uLightCount > 0) color += lightContribution(0, n, v, albedo);
    if (uLightCount > 1) color += lightContribution(1, n, v, albedo);
    if (uLightCount > 2) color += lightContribution(2, n, v, albedo);
    outColor = vec4(color, 1.0);
}
