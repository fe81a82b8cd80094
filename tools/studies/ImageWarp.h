// The lattice-to-image warp of `vitreo deform2d` (the paper's 2D demonstration, Schill et al.
// 1999, Fig. 6): the image a 2D lattice was built from, redrawn as the lattice deforms.
//
// Element (i, j) of a lattice built with cell size N stands for the N x N block of pixels
// starting at (N i, N j); it sits at the block's centre. Every deformed cell of the lattice (the
// quad of 4 neighbouring elements) is filled by interpolation of the source image: the quad is
// split into two triangles, each mapped affinely (barycentric texture lookup, bilinear sampling
// of the source). A ring of border vertices on the image's outer edge, each following its
// nearest element, makes the rest state cover every pixel. Triangles that share an edge share
// its vertices, and the coverage test accepts points on an edge, so the warp has no cracks where
// the lattice holds together (where links are torn, cells stretch instead of opening).
#pragma once

#include <opencv2/core.hpp>

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

#include "core/Lattice.h"

namespace vitreo {

/// A grid of warp vertices, `cols` x `rows`, row-major. Each vertex samples the source image at
/// `src` and lands in the output image at `dst` (pixel coordinates, pixel centres at integers).
struct WarpMesh {
    int cols = 0;
    int rows = 0;
    std::vector<std::array<float, 2>> src;
    std::vector<std::array<float, 2>> dst;
};

struct WarpStats {
    size_t triangles = 0;   ///< triangles drawn
    size_t degenerate = 0;  ///< triangles skipped for (near) zero area
    size_t covered = 0;     ///< output pixels written at least once
};

/// Draws every cell of `mesh` into `out` (CV_8UC1, its size is the output size; pixels no
/// triangle covers keep their values). `source` is CV_8UC1, sampled bilinearly with clamping
/// at its edges. Cells are drawn in row-major order, so where the lattice folds over itself the
/// later cell wins. `coverage`, when given, is resized to `out` and set to 255 where a
/// triangle covered the pixel centre, 0 elsewhere.
WarpStats warpImage(const cv::Mat& source, const WarpMesh& mesh, cv::Mat& out,
                    cv::Mat* coverage = nullptr);

/// How a 2D lattice built from an image (core::Lattice::fromImage, one element per pixel or per
/// `cell` x `cell` block) sits on that image.
class ImageLatticeMap {
public:
    /// `lattice` must hold exactly the elements (i, j, 0), 0 <= i < ceil(width / cell),
    /// 0 <= j < ceil(height / cell); throws ValueError otherwise.
    ImageLatticeMap(const core::Lattice& lattice, int imageWidth, int imageHeight, int cell);

    int cols() const { return cols_; }  ///< elements per row
    int rows() const { return rows_; }  ///< elements per column
    int cell() const { return cell_; }
    int imageWidth() const { return width_; }
    int imageHeight() const { return height_; }

    /// Element of lattice coordinate (i, j).
    uint32_t element(int i, int j) const { return elements_[static_cast<size_t>(j) * cols_ + i]; }
    /// Element whose block holds pixel (x, y) (which must lie inside the image).
    uint32_t elementAtPixel(int x, int y) const { return element(x / cell_, y / cell_); }

    /// Rest position of element (i, j) in image pixel coordinates (its block's centre).
    std::array<float, 2> restImagePosition(int i, int j) const {
        return {centreX_[i], centreY_[j]};
    }
    /// Current position of element e in image pixel coordinates: rest position plus `cell`
    /// times its lattice displacement.
    std::array<float, 2> imagePosition(const core::Lattice& lattice, uint32_t e) const;
    /// Lattice (index-space) position at which element (i, j) sits when its image position is
    /// p (the inverse of imagePosition).
    core::Vec3f latticePosition(int i, int j, const std::array<float, 2>& p) const {
        return {float(i) + (p[0] - centreX_[i]) / float(cell_),
                float(j) + (p[1] - centreY_[j]) / float(cell_), 0.0f};
    }

    /// The warp mesh of the current lattice state: (cols + 2) x (rows + 2) vertices, the
    /// elements plus the border ring; `dst` is shifted by `offset` (a margin around the image).
    WarpMesh mesh(const core::Lattice& lattice, std::array<float, 2> offset = {0, 0}) const;

private:
    int width_, height_, cell_, cols_, rows_;
    std::vector<uint32_t> elements_;  // (i, j) -> element
    std::vector<uint32_t> cellOf_;    // element -> j * cols + i
    std::vector<float> centreX_, centreY_;
};

/// Links of a 2D lattice (each link once, as (element, its +x or +y neighbour)) whose offset
/// lies outside its hard limits on any axis by more than `tolerance` voxels (the test of
/// core::checkLinks, but naming the links so they can be marked).
std::vector<std::pair<uint32_t, uint32_t>> violatedLinks(const core::Lattice& lattice,
                                                         float tolerance = 1e-4f);

}  // namespace vitreo
