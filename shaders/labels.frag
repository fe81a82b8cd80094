#version 450 core
// The ground truth of a frame's first opaque surfaces (render::Renderer::labels): the mesh
// instance's label and the camera-space depth along the view axis. The first light's visibility
// on them comes from the mesh pass (mesh.frag's outVisibility), which shaded them with it.
in vec3 vWorld;
in vec3 vNormal;
in vec3 vObject;
in vec2 vUv;

uniform float uLabel;
uniform mat4 uCameraFromWorld;

layout(location = 0) out vec4 outLabel;

void main() {
    float depth = -(uCameraFromWorld * vec4(vWorld, 1.0)).z;
    outLabel = vec4(uLabel, 0.0, depth, 1.0);
}
