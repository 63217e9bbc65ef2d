# The elevation models (GeoTIFF in EPSG:4326, SRTM .hgt) the pods load at start, on a volume they
# mount read-only at /terrain (AIRDROP_TERRAIN in deployment.yaml). Fill it once, e.g. from a
# pod that mounts it read-write, or bind it to a pre-provisioned PersistentVolume (NFS, a cloud
# file share) that already holds them. ReadOnlyMany, so every replica mounts it at once. An
# empty volume loads no model; a file in it that does not read stops the pod's start, and its
# log names the file.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: airdrop-planner-terrain
  labels:
    app.kubernetes.io/name: airdrop-planner
spec:
  accessModes:
    - ReadOnlyMany
  resources:
    requests:
      storage: 2Gi
