# The shared volume the shards write their partials to and the merge reads them from: any
# ReadWriteMany storage class (NFS, CephFS, a cloud file store).
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: egolab-partials
  labels:
    app.kubernetes.io/name: egolab
spec:
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 20Gi
