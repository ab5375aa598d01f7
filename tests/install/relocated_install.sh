#!/usr/bin/env bash
# The installed odraz stands alone: install the build tree into a prefix,
# move the prefix, and from another working folder render the default scene,
# draw a `bsdf --plot` PNG, run `study --quick` and plot it with the command it
# prints. Nothing may come from the build or source tree:
#  - the install holds no symbolic links (the build tree's data folder is links
#    into the source tree);
#  - the default scene that rendered is the moved prefix's (odraz:scene);
#  - the plot command names the moved prefix's script;
#  - with the moved prefix's plot scripts taken away, `bsdf --plot` fails,
#    naming the moved prefix (so no other copy was within reach).
# usage: relocated_install.sh BUILD_DIR WORK_DIR
set -euo pipefail
build=$1
work=$2
fail() { echo "relocated_install: FAIL: $*" >&2; exit 1; }

rm -rf "$work"
mkdir -p "$work"
cmake --install "$build" --prefix "$work/prefix" >/dev/null
mv "$work/prefix" "$work/moved"
prefix=$work/moved
links=$(find "$prefix" -type l | head -5)
[ -z "$links" ] || fail "the install holds symbolic links: $links"

mkdir "$work/elsewhere"
cd "$work/elsewhere"
unset ODRAZ_DATA_DIR
odraz=$prefix/bin/odraz

# The default scene, from the moved prefix.
"$odraz" render --spp 2 --width 32 -o default.exr --quiet
[ -s default.exr ] || fail "no default.exr"
scene_attr=$(iinfo -v default.exr | sed -n 's/^ *odraz:scene: "\(.*\)"$/\1/p')
[ "$scene_attr" = "$prefix/share/odraz/scenes/cornell-box.gltf" ] ||
  fail "the default scene came from '$scene_attr', not the moved prefix"

# A goniometric plot through the installed script (matplotlib).
"$odraz" bsdf ward --alpha-x 0.2 --alpha-y 0.2 --plot ward.png >/dev/null
[ -s ward.png ] || fail "no ward.png"

# A quick study and its plot, with the command the study prints.
"$odraz" study builtin:cornell --quick --out study 2>study.log >/dev/null
plot_cmd=$(sed -n 's/.*; plot with \(.*\)$/\1/p' study.log)
case $plot_cmd in
  *"$prefix/share/odraz/scripts/plot_study.py"*) ;;
  *) fail "the study's plot command does not name the moved prefix: '$plot_cmd'" ;;
esac
eval "$plot_cmd" >/dev/null
ls study/*.png >/dev/null 2>&1 || fail "the study plot wrote no PNG"

# Without the moved prefix's scripts, nothing else is found.
mv "$prefix/share/odraz/scripts" "$work/scripts-away"
if "$odraz" bsdf ward --plot again.png >/dev/null 2>err.txt; then
  fail "bsdf --plot worked without the installed plot script (it reached another copy)"
fi
grep -q "$prefix/share/odraz" err.txt || fail "the message does not name the moved prefix: $(cat err.txt)"
mv "$work/scripts-away" "$prefix/share/odraz/scripts"
echo "relocated_install: PASS (prefix moved to $prefix)"
rm -rf "$work"
