#version 450 core
#include "lights.glsl"
#include "volume_common.glsl"
// The ground truth of a frame's first opaque surfaces (render::Renderer::labels): the mesh
// instance's label, the first light's visibility past the shadow casters (the PCSS lookup that
// shades the surface in mesh.frag, so the labels' shadow is the rendered one) and the
// camera-space depth along the view axis.
in vec3 vWorld;
in vec3 vNormal;
in vec3 vObject;
in vec2 vUv;

uniform vec3 uEye;
uniform float uLabel;
uniform mat4 uCameraFromWorld;

layout(location = 0) out vec4 outLabel;

void main() {
    vec3 n = normalize(vNormal);
    if (dot(n, uEye - vWorld) < 0.0) n = -n;  // two-sided, as mesh.frag
    float visibility = uLightCount > 0 ? meshVisibility(0, vWorld, n, true) : 1.0;
    float depth = -(uCameraFromWorld * vec4(vWorld, 1.0)).z;
    outLabel = vec4(uLabel, visibility, depth, 1.0);
}
