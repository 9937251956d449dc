# Merge the shards of examples/k8s-indexed-job.yaml once that Job is complete:
#   kubectl wait --for=condition=complete job/gearwear-ensemble --timeout=24h
#   kubectl apply -f examples/k8s-merge-job.yaml
# `gearwear merge` refuses missing, duplicated, unfinished or foreign shards with a message
# naming them, so a premature merge fails loudly instead of writing a partial result.
apiVersion: batch/v1
kind: Job
metadata:
  name: gearwear-merge
  labels:
    app: gearwear
    step: merge
spec:
  backoffLimit: 2
  template:
    spec:
      restartPolicy: Never
      containers:
        - name: merge
          image: registry.example.com/gearwear:0.1.0
          command: ["sh", "-c"]
          args:
            - gearwear merge /data/run/shard-* --out /data/run/merged --force
          volumeMounts:
            - name: data
              mountPath: /data
      volumes:
        - name: data
          persistentVolumeClaim:
            claimName: gearwear-data
