#!/bin/sh
# Make the hidden-line drawings the README shows (docs/*.svg) from the samples.
set -e
cd "$(dirname "$0")/.."
illustrate draw samples/bracket.step -o docs/bracket_iso.svg --view iso --hidden
illustrate draw samples/shaft.step -o docs/shaft_front.svg --view 1,-3,-1 --hidden --smooth
illustrate draw samples/interpenetrating.step -o docs/interpenetrating_iso.svg --view iso --hidden
