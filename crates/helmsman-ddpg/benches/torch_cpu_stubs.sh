#!/usr/bin/env bash
# Builds empty stand-ins for the CUDA-only shared libraries that the provisioned PyTorch
# wheel links (cuDNN, cuBLAS, NCCL, ...), so that `import torch` works on a machine
# without them. The CPU code path never calls into these libraries. From the crate folder:
#   bash benches/torch_cpu_stubs.sh            # stubs into <checkout>/target/torchstubs
#   LD_LIBRARY_PATH=../../target/torchstubs:$LD_LIBRARY_PATH PYTHONPATH=../../target/libtorch \
#       python3 benches/ddpg_update_torch.py
# The wheel is found in $LIBTORCH (default <checkout>/target/libtorch, where xtask puts it),
# or TORCH_LIB names its torch/lib folder directly.
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../../.." && pwd)
out=${1:-$root/target/torchstubs}
lib=${TORCH_LIB:-${LIBTORCH:-$root/target/libtorch}/torch/lib}
mkdir -p "$out"
nm -D --undefined-only "$lib"/*.so 2>/dev/null | awk '{print $NF}' | sort -u > "$out/undefined.txt"
stub() { # soname, version node (empty: unversioned), name pattern for unversioned symbols
  local so=$1 ver=$2 pat=$3 syms
  if [ -n "$ver" ]; then syms=$(grep -P "@$ver\$" "$out/undefined.txt" | sed 's/@.*//' | sort -u || true)
  else syms=$(grep -v "@" "$out/undefined.txt" | grep -E "$pat" | sort -u || true); fi
  { echo 'void helmsman_stub_unused(void) {}'; for s in $syms; do echo "void $s(void) {}"; done; } > "$out/$so.c"
  if [ -n "$ver" ]; then echo "$ver { global: *; };" > "$out/$so.map"; else echo "{ global: *; };" > "$out/$so.map"; fi
  gcc -shared -fPIC -o "$out/$so" -Wl,-soname,"$so" -Wl,--version-script="$out/$so.map" "$out/$so.c"
}
for so in libcusparse.so.12 libcufft.so.12 libcublas.so.13 libcublasLt.so.13 libcudnn.so.9 libnvrtc.so.13 libcusolver.so.12; do
  stub "$so" "$so" ""
done
stub libnvshmem_host.so.3 NVSHMEM ""
stub libcufile.so.0 "" "^cuFile"
stub libnccl.so.2 "" "^nccl|^pnccl"
stub libcusparseLt.so.0 "" "^cusparseLt"
echo "stubs in $out"
