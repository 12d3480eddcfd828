# The serial reference backend writes the run file and the checkpoint of the CPU backend, bitwise,
# under the paper's law and the spring law; it resumes the CPU backend's checkpoint bitwise; an
# unknown backend is refused.
source "$(dirname "$0")/common.sh"
scene=$src/tests/scenes/tiny.toml
"$drumseg" run "$scene" -o "$work/cpu.h5" --threads 2 2>/dev/null
"$drumseg" run "$scene" -o "$work/serial.h5" --backend serial 2>/dev/null
same_run "$work/cpu.h5" "$work/serial.h5"
spring=(--set contact.tangential=spring --set time.rotations=0.1)
"$drumseg" run "$scene" -o "$work/cpu_spring.h5" "${spring[@]}" 2>/dev/null
"$drumseg" run "$scene" -o "$work/serial_spring.h5" --backend serial "${spring[@]}" 2>/dev/null
same_run "$work/cpu_spring.h5" "$work/serial_spring.h5"
"$drumseg" run "$scene" -o "$work/half.h5" --set time.rotations=0.1 2>/dev/null
"$drumseg" run "$scene" -o "$work/half.h5" --backend serial --resume 2>/dev/null
same_run "$work/cpu.h5" "$work/half.h5"
if out=$("$drumseg" run "$scene" -o "$work/bad.h5" --backend gpu 2>&1); then fail "--backend gpu was accepted"; fi
grep -q -- "--backend: gpu not in {cpu,serial,slab}" <<<"$out" || fail "--backend gpu: $out"
[ ! -e "$work/bad.h5" ] || fail "--backend gpu left a run file"
echo "backends: 4 passed, 0 failed"
