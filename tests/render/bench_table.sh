#!/usr/bin/env bash
# Time and peak memory of a full frame vs grid size (64^3..256^3, 640x480) and image size
# (320x240..1280x720, 128^3): one process per row, so each peak RSS is that row's own.
#   tests/render/bench_table.sh [BUILD_DIR]
set -euo pipefail
build=${1:-build-render}
export MESA_SHADER_CACHE_DIR=${MESA_SHADER_CACHE_DIR:-$build/test-cache/mesa}
bench=$build/bin/vitreo_bench_render
printf '%-28s %10s %10s %10s %10s %12s\n' case frame_ms light_ms mesh_ms march_ms peak_rss_MB
for filter in 'GridSize/64/' 'GridSize/96/' 'GridSize/128/' 'GridSize/192/' 'GridSize/256/' \
              'ImageSize/320/240/' 'ImageSize/640/480/' 'ImageSize/1280/720/'; do
    # Columns by their header's names: the counters' order follows their names.
    "$bench" --benchmark_filter="^$filter" --benchmark_format=csv 2> /dev/null \
        | awk -F, -v name="$filter" '
              $1 == "name" { for (i = 1; i <= NF; ++i) { gsub(/"/, "", $i); col[$i] = i }; next }
              $1 ~ /iterations/ {
                  printf "%-28s %10.0f %10.0f %10.0f %10.0f %12.0f\n", name, $col["real_time"],
                         $col["light_ms"], $col["mesh_ms"], $col["march_ms"], $col["peak_rss_MB"] }'
done
