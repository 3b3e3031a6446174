#!/bin/sh
# Render the plates the README shows (docs/*.png) from the samples, at 800x600.
set -e
cd "$(dirname "$0")/.."
illustrate plate samples/teapot_cup.toml -o docs/teapot_cup.png
illustrate plate samples/water_drop.toml -o docs/water_drop.png
illustrate plate samples/bracket.step -o docs/bracket_plate.png --overlay
