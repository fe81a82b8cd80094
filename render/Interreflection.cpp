#include "render/Interreflection.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "render/Error.h"

namespace vitreo::render {

namespace {

// An occluder in its object frame, where the segment is tested: its triangles and their box.
struct Occluder {
    const Mesh* mesh;
    Eigen::Affine3f objectFromWorld;
    Eigen::Vector3f lo, hi;
};

std::vector<Occluder> occludersOf(const std::vector<MeshInstance>& instances) {
    std::vector<Occluder> out;
    for (const MeshInstance& inst : instances) {
        if (!inst.material.castsShadow || !inst.mesh || inst.mesh->positions.empty()) continue;
        Occluder o{inst.mesh, inst.worldFromObject.inverse(), Eigen::Vector3f::Constant(INFINITY),
                   Eigen::Vector3f::Constant(-INFINITY)};
        for (const Eigen::Vector3f& p : inst.mesh->positions) {
            o.lo = o.lo.cwiseMin(p);
            o.hi = o.hi.cwiseMax(p);
        }
        out.push_back(o);
    }
    return out;
}

// Whether the segment o + t d, 0 < t < 1, meets the box (slabs).
bool segmentMeetsBox(const Eigen::Vector3f& o, const Eigen::Vector3f& d, const Eigen::Vector3f& lo,
                     const Eigen::Vector3f& hi) {
    float t0 = 0.0f, t1 = 1.0f;
    for (int a = 0; a < 3; ++a) {
        if (std::abs(d[a]) < 1e-12f) {
            if (o[a] < lo[a] || o[a] > hi[a]) return false;
            continue;
        }
        float ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta);
        t1 = std::min(t1, tb);
        if (t0 > t1) return false;
    }
    return true;
}

// Whether the segment o + t d, 0 < t < 1, crosses a triangle (Moller and Trumbore, "Fast,
// minimum storage ray-triangle intersection", Journal of Graphics Tools 2(1), 1997).
bool segmentMeetsMesh(const Eigen::Vector3f& o, const Eigen::Vector3f& d, const Mesh& m) {
    for (std::size_t t = 0; t < m.triangleCount(); ++t) {
        const Eigen::Vector3f& a = m.positions[m.indices[3 * t]];
        const Eigen::Vector3f e1 = m.positions[m.indices[3 * t + 1]] - a;
        const Eigen::Vector3f e2 = m.positions[m.indices[3 * t + 2]] - a;
        const Eigen::Vector3f pv = d.cross(e2);
        const float det = e1.dot(pv);
        if (std::abs(det) < 1e-12f) continue;
        const float inv = 1.0f / det;
        const Eigen::Vector3f tv = o - a;
        const float u = tv.dot(pv) * inv;
        if (u < 0.0f || u > 1.0f) continue;
        const Eigen::Vector3f qv = tv.cross(e1);
        const float v = d.dot(qv) * inv;
        if (v < 0.0f || u + v > 1.0f) continue;
        const float s = e2.dot(qv) * inv;
        if (s > 1e-5f && s < 1.0f - 1e-5f) return true;
    }
    return false;
}

bool occluded(const std::vector<Occluder>& occluders, const Eigen::Vector3f& from,
              const Eigen::Vector3f& to) {
    for (const Occluder& oc : occluders) {
        const Eigen::Vector3f o = oc.objectFromWorld * from;
        const Eigen::Vector3f d = oc.objectFromWorld * to - o;
        if (segmentMeetsBox(o, d, oc.lo, oc.hi) && segmentMeetsMesh(o, d, *oc.mesh)) return true;
    }
    return false;
}

}  // namespace

SphericalEnclosure makeSphericalEnclosure(
    const Eigen::Vector3f& centre, float radiusMm, int patches,
    const std::function<Eigen::Vector3f(const Eigen::Vector3f& direction)>& albedoTowards) {
    if (patches < 1 || !(radiusMm > 0.0f))
        throw ValueError("enclosure: needs at least one patch and a positive radius");
    SphericalEnclosure e;
    e.centre = centre;
    e.radiusMm = radiusMm;
    // The Fibonacci lattice: z uniform in (-1, 1) (equal areas, Archimedes), the azimuth turned
    // by the golden angle from one patch to the next.
    const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
    for (int k = 0; k < patches; ++k) {
        const double z = 1.0 - (2.0 * k + 1.0) / patches, r = std::sqrt(1.0 - z * z);
        const double phi = golden * k;
        const Eigen::Vector3f d(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z));
        e.directions.push_back(d);
        e.albedo.push_back(albedoTowards(d));
    }
    return e;
}

Eigen::Vector3f interreflectedIrradiance(const SphericalEnclosure& enclosure,
                                         const std::vector<SpotLight>& spots,
                                         const std::vector<MeshInstance>& occluders) {
    const std::size_t n = enclosure.directions.size();
    if (n == 0 || spots.empty()) return Eigen::Vector3f::Zero();
    const std::vector<Occluder> blockers = occludersOf(occluders);
    const Eigen::Array3f sigma = enclosure.extinctionPerMm.array();
    Eigen::Array3d reflected = Eigen::Array3d::Zero(), meanAlbedo = Eigen::Array3d::Zero();
    for (std::size_t k = 0; k < n; ++k) {
        const Eigen::Array3f rho = enclosure.albedo[k].array();
        meanAlbedo += rho.cast<double>();
        if (rho.maxCoeff() <= 0.0f) continue;
        const Eigen::Vector3f inward = -enclosure.directions[k];
        const Eigen::Vector3f p = enclosure.centre - enclosure.radiusMm * inward;
        for (const SpotLight& spot : spots) {
            const Eigen::Vector3f toLamp = spot.position - p;
            const float dist = toLamp.norm(), cosWall = inward.dot(toLamp) / std::max(dist, 1e-9f);
            if (cosWall <= 0.0f) continue;
            const Eigen::Array3f e = spotIrradiance(spot, p).array() * cosWall;
            if (e.maxCoeff() <= 0.0f || occluded(blockers, p, spot.position)) continue;
            reflected += (rho * e * (-sigma * dist).exp()).cast<double>();
        }
    }
    reflected /= double(n);
    meanAlbedo /= double(n);
    // Each exchange between wall points crosses the medium along the sphere's mean chord, 4R/3.
    const Eigen::Array3d exchange =
        (-sigma.cast<double>() * (4.0 * enclosure.radiusMm / 3.0)).exp();
    return (exchange * reflected / (1.0 - exchange * meanAlbedo).max(1e-6)).cast<float>();
}

}  // namespace vitreo::render
