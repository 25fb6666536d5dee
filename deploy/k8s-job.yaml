# One vcz stress campaign as a Kubernetes indexed Job: pod K of `completions` runs
# `--shard K/SHARDS` (JOB_COMPLETION_INDEX is K), writing to a shared volume; then
#   kubectl run vcz-merge --image=vcz:latest --restart=Never -- \
#     sh -c 'vcz merge /results/shard-* --out /results/merged'
# `tests/cluster.rs` runs the container command once per index and checks the merge.
# A shard with a failing episode exits 1 (a result): the command maps that to success.
apiVersion: batch/v1
kind: Job
metadata:
  name: vcz-stress
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimit: 0
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: vcz:latest
          env:
            - name: SHARDS
              value: "8"
            - name: WORLD
              value: worlds/gusts.toml
            - name: RUNS
              value: "200"
            - name: SEED
              value: "1"
            - name: OUT
              value: /results
          command: ["sh", "-c"]
          args:
            - vcz stress "$WORLD" --runs "$RUNS" --seed "$SEED" --shard "$JOB_COMPLETION_INDEX/$SHARDS" --jobs 1 --quiet --out "$OUT/shard-$JOB_COMPLETION_INDEX" || test $? -eq 1
          volumeMounts:
            - name: results
              mountPath: /results
      volumes:
        - name: results
          persistentVolumeClaim:
            claimName: vcz-results
