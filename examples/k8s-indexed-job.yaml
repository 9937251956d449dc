# A gearwear ensemble as a Kubernetes Indexed Job: one pod per shard, results on a shared
# volume, then a merge Job.
#
#   kubectl apply -f examples/k8s-indexed-job.yaml           # PVC + ensemble Job
#   kubectl wait --for=condition=complete job/gearwear-ensemble --timeout=24h
#   kubectl apply -f examples/k8s-merge-job.yaml             # merge the shards
#
# The pod sees only its JOB_COMPLETION_INDEX, not the Job's `completions`, so the shard count
# is passed as GEARWEAR_SHARD_COUNT and must equal `completions`. `--resume` makes a retried
# pod (backoffLimitPerIndex) continue from its last finished batch. The image must contain the
# gearwear binary (e.g. `cargo install --path crates/gearwear-cli` in a rust image, copied into a slim one).
#
# backoffLimitPerIndex needs Kubernetes >= 1.28 (feature gate JobBackoffLimitPerIndex; on by
# default from 1.29); on older clusters delete it and rely on backoffLimit. The shards and the
# merge share the volume below, so its storage class must offer ReadWriteMany (NFS, CephFS, a
# cloud file service). A pod does not see SLURM's variables: pass --threads to match the CPU
# request, or rayon starts one thread per core of the node.
apiVersion: v1
kind: PersistentVolumeClaim
metadata:
  name: gearwear-data
spec:
  accessModes: ["ReadWriteMany"]
  resources:
    requests:
      storage: 20Gi
---
apiVersion: batch/v1
kind: Job
metadata:
  name: gearwear-ensemble
  labels:
    app: gearwear
    step: ensemble
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimitPerIndex: 3
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: shard
          image: registry.example.com/gearwear:0.1.0
          env:
            - name: GEARWEAR_SHARD_COUNT
              value: "8" # = completions
          command: ["sh", "-c"]
          args:
            - >-
              gearwear ensemble
              --sample wear_cycles=uniform:0:1e7
              --sample wear_coefficient=lognormal:4e-17:0.3
              --sample load=normal:0.04:0.004
              --trajectories 1000000 --seed 2026
              --periods 1000 --transient 500 --backend auto
              --out /data/run/shard-$JOB_COMPLETION_INDEX
              --resume --quiet
          resources:
            requests:
              cpu: "8"
              memory: 4Gi
            limits:
              memory: 6Gi
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: gearwear-data
