#!/bin/sh
# Regenerates the gallery of run figures in docs/gallery/ from the release binary:
# every figure of steady-1200 (a steady run: spectra with the expected lines) and the
# speed, current and spectrograms of switch-open (an inverter fault at 1 s), and the
# sensors' figure of steady-1200 with one sun tooth missing
# (docs/examples/sun-missing-tooth.toml), as PNG.
#
#   cargo build --release -p epicycle-cli && docs/gallery/make.sh
#
# EPICYCLE=path/to/epicycle uses another binary.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
bin=${EPICYCLE:-$root/target/release/epicycle}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
rm -f "$here"/*.png
"$bin" simulate steady-1200 --format npz --out "$tmp/steady-1200" > /dev/null
for f in "$tmp/steady-1200"/*.png; do
    cp "$f" "$here/steady-1200-$(basename "$f")"
done
"$bin" simulate switch-open --format npz --out "$tmp/switch-open" > /dev/null
for f in speed current current_spectrogram vibration_spectrogram; do
    cp "$tmp/switch-open/$f.png" "$here/switch-open-$f.png"
done
"$bin" simulate steady-1200 --config "$root/docs/examples/sun-missing-tooth.toml" \
    --format npz --out "$tmp/sun-missing-tooth" > /dev/null
cp "$tmp/sun-missing-tooth/sensors.png" "$here/sun-missing-tooth-sensors.png"
ls -l "$here"/*.png
