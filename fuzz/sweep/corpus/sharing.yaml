# Study 3 (docs/dse.md): sharing units and caching patches. Intersection units 1..16
# behind one host interface, and the host bus width: cycles, per-unit utilization and
# (with the area model) area; where the host-interface bottleneck goes. The points below
# add the shared box and ray-box units (1, 2 or 4 of each over the four quadrants) and the
# patch cache (root patches kept on chip per unit), alone and with 4 intersection units.
#   rbsim sweep configs/sweeps/sharing.yaml         (24 points; out/sweeps/sharing/)
run: ../run/quick.yaml
set: {camera.width: 64, camera.height: 48}
grid:
  arch.intersection_units: [1, 2, 4, 8, 16]
  arch.host_interface.bus_bytes: [4, 8, 16]
points:
  - {arch.subdivision.box_units: 2, arch.subdivision.ray_box_units: 2}
  - {arch.subdivision.box_units: 1, arch.subdivision.ray_box_units: 1}
  - {arch.subdivision.box_units: 4, arch.subdivision.ray_box_units: 1}
  - {arch.subdivision.box_units: 2, arch.subdivision.ray_box_units: 1}
  - {arch.host_interface.patch_cache_entries: 1}
  - {arch.host_interface.patch_cache_entries: 4}
  - {arch.host_interface.patch_cache_entries: 16}
  - {arch.intersection_units: 4, arch.host_interface.patch_cache_entries: 16,
     arch.subdivision.box_units: 2, arch.subdivision.ray_box_units: 1}
  - {arch.intersection_units: 4, arch.host_interface.patch_cache_entries: 16}
