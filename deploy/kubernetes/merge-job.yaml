# The merge of the study's shards, once egolab-study has completed:
#   kubectl wait --for=condition=complete job/egolab-study --timeout=24h && kubectl apply -f merge-job.yaml
# It refuses (exit code 2, naming them) missing or foreign shards; the report folder lands
# on the shared volume as /partials/report.
apiVersion: batch/v1
kind: Job
metadata:
  name: egolab-merge
  labels:
    app.kubernetes.io/name: egolab
spec:
  backoffLimit: 0
  template:
    metadata:
      labels:
        app.kubernetes.io/name: egolab
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: egolab:latest
          imagePullPolicy: IfNotPresent
          workingDir: /egolab
          command: ["/bin/sh", "-c"]
          args:
            - >-
              exec egolab merge $(seq -f "/partials/shard-%g-of-7.partial" 0 6)
              --out /partials/report
          resources:
            requests: {cpu: "1", memory: 2Gi}
          volumeMounts:
            - name: partials
              mountPath: /partials
      volumes:
        - name: partials
          persistentVolumeClaim:
            claimName: egolab-partials
