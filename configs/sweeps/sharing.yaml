# Study 3 (docs/dse.md): sharing units and caching patches. Intersection units 1..16
# behind one host interface, and the host bus width: cycles, per-unit utilization and
# (with the area model) area; where the host-interface bottleneck goes. The shared box
# and ray-box units and the patch cache join as axes when they exist:
# arch.subdivision.box_units, arch.subdivision.ray_box_units, arch.host_interface.patch_cache_entries.
#   rbsim sweep configs/sweeps/sharing.yaml         (15 points; out/sweeps/sharing/)
run: ../run/quick.yaml
set: {camera.width: 64, camera.height: 48}
grid:
  arch.intersection_units: [1, 2, 4, 8, 16]
  arch.host_interface.bus_bytes: [4, 8, 16]
