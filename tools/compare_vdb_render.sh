#!/usr/bin/env bash
# Side-by-side comparison of `vitreo render-vdb` with OpenVDB's `vdb_render` on the same
# semi-transparent fog spheres (128^3 and 256^3), 640x480, step 1 voxel, shadow step 3, one
# directional light, 2 CPUs. Writes both images, a side-by-side PNG and a timing table.
#
#   tools/compare_vdb_render.sh [BUILD_DIR] [OUT_DIR]
#
# BUILD_DIR holds bin/vitreo and bin/vitreo_make_sphere_vdb (default: build-render).
# Requires vdb_render (libopenvdb-tools) and oiiotool/idiff (openimageio-tools).
set -euo pipefail
build=${1:-build-render}
out=${2:-$build/vdb-compare}
mkdir -p "$out"
export MESA_SHADER_CACHE_DIR=${MESA_SHADER_CACHE_DIR:-$build/test-cache/mesa}
vitreo=$build/bin/vitreo
make_vdb=$build/bin/vitreo_make_sphere_vdb
for tool in "$vitreo" "$make_vdb" vdb_render; do
    command -v "$tool" > /dev/null || { echo "missing $tool" >&2; exit 2; }
done

now() { date +%s.%N; }
table=$out/timings.txt
printf '%-6s %12s %12s %8s  %s\n' grid vdb_render_s vitreo_s ratio "idiff (vitreo vs vdb_render)" \
    | tee "$table"
for n in 128 256; do
    vdb=$out/sphere$n.vdb
    [ -f "$vdb" ] || "$make_vdb" "$n" "$vdb" > /dev/null
    # The 256^3 sphere has twice the voxels along a ray: halve the per-voxel coefficients so
    # both are equally semi-transparent.
    if [ "$n" = 128 ]; then absorb=0.01; scatter=0.02; else absorb=0.005; scatter=0.01; fi
    common=(-name density -res 640x480 -translate 0,0,22 -lookat 0,0,0 -up 0,1,0 -fov 45
            -absorb $absorb,$absorb,$absorb -scatter $scatter,$scatter,$scatter
            -light 0.3,0.3,1,0.7,0.7,0.7 -step 1 -shadowstep 3 -cpus 2)
    t0=$(now)
    vdb_render "$vdb" "$out/vdb_render_$n.png" "${common[@]}"
    t1=$(now)
    "$vitreo" render-vdb "$vdb" "$out/vitreo_$n.png" "${common[@]}" --linear-png -v > "$out/vitreo_$n.log"
    t2=$(now)
    tv=$(echo "$t1 - $t0" | bc -l); tr=$(echo "$t2 - $t1" | bc -l)
    ratio=$(echo "$tv / $tr" | bc -l)
    # vdb_render writes linear RGB; --linear-png makes vitreo write the same encoding (opaque
    # alpha), so idiff compares the RGB channels.
    oiiotool "$out/vitreo_$n.png" --ch R,G,B -o "$out/vitreo_${n}_rgb.png"
    cmp=$(idiff "$out/vitreo_${n}_rgb.png" "$out/vdb_render_$n.png" 2>&1 | grep -E "Mean error|Max error" \
          | tr -s ' ' | paste -sd';' || true)
    printf '%-6s %12.2f %12.2f %8.1f  %s\n' "${n}^3" "$tv" "$tr" "$ratio" "$cmp" | tee -a "$table"
    if command -v oiiotool > /dev/null; then
        oiiotool "$out/vdb_render_$n.png" "$out/vitreo_${n}_rgb.png" --mosaic 2x1 \
            -o "$out/side_by_side_$n.png" 2> /dev/null || true
    fi
done
echo "images and timings in $out"
