#!/bin/sh
# Build the framework test fixture into an FMU.
#
#   tests/framework_fixture/build.sh OUTDIR
#
# FIXTURE_CFLAGS adds compiler flags (the harness's fault tests inject faults with it).
# produces OUTDIR/VanDerPolFixture/ (the unpacked FMU: modelDescription.xml,
# sources/, binaries/linux64/VanDerPolFixture.so) and OUTDIR/VanDerPolFixture.fmu.
# The FMI headers come from fmpy (FMPY_CCODE overrides the location); they are
# only needed to compile and are not shipped.
set -eu

here=$(cd "$(dirname "$0")" && pwd)
framework=$(cd "$here/../../fmuexport/backend/framework" && pwd)
out=${1:?usage: build.sh OUTDIR}
id=VanDerPolFixture
python=${PYTHON:-python3}
ccode=${FMPY_CCODE:-$("$python" -c 'import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), "c-code"))')}

fmu="$out/$id"
rm -rf "$fmu" "$out/$id.fmu"
mkdir -p "$fmu/sources" "$fmu/binaries/linux64"

cp "$here/modelDescription.xml" "$fmu/"
cp "$framework/model.h" "$framework/cosimulation.h" "$framework/cosimulation.c" \
   "$framework/fmi2Functions.c" "$here/config.h" "$here/model.c" "$fmu/sources/"

# Compile from sources/ exactly as shipped (model.h and config.h found there).
(cd "$fmu/sources" &&
 gcc -std=c99 -O2 -fPIC -shared -Wall -Wextra -Wpedantic -Werror -fvisibility=hidden \
     ${FIXTURE_CFLAGS:-} -I"$ccode" -I. fmi2Functions.c cosimulation.c model.c -lm \
     -o "../binaries/linux64/$id.so")

# Zip with paths relative to the FMU root (no directory prefix).
"$python" - "$fmu" "$out/$id.fmu" <<'PY'
import os, sys, zipfile
root, target = sys.argv[1], sys.argv[2]
with zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as z:
    for d, _, files in sorted(os.walk(root)):
        for f in sorted(files):
            p = os.path.join(d, f)
            z.write(p, os.path.relpath(p, root).replace(os.sep, "/"))
PY
echo "$out/$id.fmu"
