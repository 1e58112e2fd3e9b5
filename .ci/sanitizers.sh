#!/usr/bin/env bash
# The whole test suite under AddressSanitizer and UBSan (viewer off), run on
# demand: `.ci/sanitizers.sh`. Kept out of `.ci/run`, whose 25-minute budget
# the README's build and the fresh-machine check now fill on a 2-core VM (an
# ASan build of bmd_core with Embree, CGAL and Eigen alone takes 8-17 min).
set -uo pipefail
cd "$(dirname "$0")/.."
source .ci/steps.sh
step "configure (sanitizers)" cmake -S . -B build-asan -DBMD_SANITIZE=ON -DBMD_BUILD_VIEWER=OFF
step "build (sanitizers)" cmake --build build-asan -j"$(nproc)"
step "tests (sanitizers)" ctest --test-dir build-asan --output-on-failure -j2
step_summary
