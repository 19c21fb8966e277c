#!/usr/bin/env bash
# The project's test command (README): every unit, property, integration and cross-process test.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo test --workspace --locked "$@"
