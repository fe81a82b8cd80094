// The renderer's GPU copies of meshes follow the meshes themselves, not the addresses they
// happen to live at: a new mesh built where a destroyed one lived is uploaded afresh.
#include <cstdint>
#include <cstring>
#include <optional>
#include <utility>

#include "tests/render/RenderTestUtil.h"

namespace vitreo::render {
namespace {

constexpr int kCacheW = 64, kCacheH = 48;

RenderSettings cacheSettings() {
    RenderSettings rs;
    rs.width = kCacheW;
    rs.height = kCacheH;
    rs.shadowMapSize = 256;
    return rs;
}

Camera cacheCamera() {
    return Camera::lookAt({0, 0, 20}, {0, 0, 0}, {0, 1, 0}, 40.0f);
}

Lights cacheLights() {
    Lights lights;
    SpotLight l;
    l.position = {3, 4, 12};
    l.direction = {-0.2f, -0.3f, -1.0f};
    lights.spots.push_back(l);
    lights.ambient.intensity = 0.2f;
    return lights;
}

Image renderOne(Renderer& r, const Mesh& mesh) {
    MeshInstance inst;
    inst.mesh = &mesh;
    r.setMeshes({inst});
    return r.render(cacheCamera(), cacheLights());
}

bool sameBytes(const Image& a, const Image& b) {
    return a.size() == b.size() && a.type() == b.type() &&
           std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

TEST(MeshCache, NewMeshAtAFreedMeshsAddressIsUploadedAfresh) {
    Renderer r(test::sharedContext(), cacheSettings());
    std::optional<Mesh> slot;
    slot.emplace(makeSphere(4.0f, 24, 12));
    const Mesh* first = &*slot;
    const Image a = renderOne(r, *slot);
    slot.reset();
    slot.emplace(makeQuad(9.0f));
    ASSERT_EQ(first, &*slot) << "the test needs mesh B in mesh A's storage";
    const Image b = renderOne(r, *slot);

    Renderer fresh(test::sharedContext(), cacheSettings());
    const Image expected = renderOne(fresh, *slot);
    EXPECT_FALSE(sameBytes(a, expected)) << "the sphere and the quad should look different";
    EXPECT_TRUE(sameBytes(b, expected)) << "the renderer drew mesh A's stale GPU copy";
}

TEST(MeshCache, TouchAfterAnInPlaceChangeUploadsAgain) {
    Renderer r(test::sharedContext(), cacheSettings());
    Mesh mesh = makeSphere(4.0f, 24, 12);
    const Image sphere = renderOne(r, mesh);
    const Mesh quad = makeQuad(9.0f);
    mesh.positions = quad.positions;
    mesh.normals = quad.normals;
    mesh.uvs = quad.uvs;
    mesh.indices = quad.indices;
    mesh.touch();
    const Image changed = renderOne(r, mesh);

    Renderer fresh(test::sharedContext(), cacheSettings());
    EXPECT_FALSE(sameBytes(sphere, changed));
    EXPECT_TRUE(sameBytes(changed, renderOne(fresh, quad)));
}

TEST(MeshCache, EveryConstructionCopyMoveAndTouchGivesANewGeneration) {
    Mesh a = makeQuad(1.0f);
    const std::uint64_t g0 = a.generation();
    Mesh b = a;
    EXPECT_NE(b.generation(), g0);
    EXPECT_EQ(a.generation(), g0);  // copying leaves the source as it was
    const std::uint64_t gb = b.generation();
    Mesh c = std::move(b);
    EXPECT_NE(c.generation(), gb);
    EXPECT_NE(b.generation(), gb);  // the emptied source is not the mesh it was
    const std::uint64_t gc = c.generation();
    c = a;
    EXPECT_NE(c.generation(), gc);
    const std::uint64_t ga = a.generation();
    a.touch();
    EXPECT_NE(a.generation(), ga);
}

// A renderer given a mesh, then other meshes, then the first again draws it as a fresh one
// would: the GPU copies of meshes no longer drawn are freed, not reused stale.
TEST(MeshCache, MeshesDroppedAndGivenAgainDrawAsNew) {
    Renderer r(test::sharedContext(), cacheSettings());
    const Mesh sphere = makeSphere(4.0f, 24, 12), quad = makeQuad(9.0f);
    const Image first = renderOne(r, sphere);
    renderOne(r, quad);
    EXPECT_TRUE(sameBytes(renderOne(r, sphere), first));
}

}  // namespace
}  // namespace vitreo::render
