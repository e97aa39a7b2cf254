# An egolab study as an Indexed Job: pod K of N runs shard K (JOB_COMPLETION_INDEX) and writes
# its partial to the shared volume. N is `completions` (and the /7 of the command: change
# both). The image is deploy/Dockerfile's; the scenarios are in it under /egolab/scenarios.
apiVersion: batch/v1
kind: Job
metadata:
  name: egolab-study
  labels:
    app.kubernetes.io/name: egolab
spec:
  completionMode: Indexed
  completions: 7
  parallelism: 7
  # A failed shard is retried on its own (the same shard gives the same bytes).
  backoffLimitPerIndex: 2
  maxFailedIndexes: 0
  template:
    metadata:
      labels:
        app.kubernetes.io/name: egolab
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: egolab:latest
          imagePullPolicy: IfNotPresent
          workingDir: /egolab
          command: ["/bin/sh", "-c"]
          args:
            - >-
              exec egolab study scenarios/paper-study.toml --quiet --jobs 2
              --shard "$JOB_COMPLETION_INDEX/7"
              --out "/partials/shard-$JOB_COMPLETION_INDEX-of-7.partial"
          resources:
            requests: {cpu: "2", memory: 2Gi}
            limits: {memory: 4Gi}
          volumeMounts:
            - name: partials
              mountPath: /partials
      volumes:
        - name: partials
          persistentVolumeClaim:
            claimName: egolab-partials
