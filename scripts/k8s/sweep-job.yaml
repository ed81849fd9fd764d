# A sweep as a Kubernetes Indexed Job: pod I of N runs partition I/N into its own directory of
# a shared volume (here a ReadWriteMany PVC named foresight-runs). A restarted pod resumes its
# partition. When the Job completes, merge:
#   foresight manifest merge /runs/my-sweep/part-* --out /runs/my-sweep/merged
apiVersion: batch/v1
kind: Job
metadata:
  name: foresight-sweep
spec:
  completionMode: Indexed
  completions: 8
  parallelism: 8
  backoffLimitPerIndex: 3
  template:
    spec:
      restartPolicy: OnFailure
      containers:
        - name: sweep
          image: foresight:latest          # an image with foresight and foresight-worker on PATH
          resources:
            requests: { cpu: "8", memory: 16Gi }
          env:
            - name: N
              value: "8"                   # keep equal to completions
          command: ["/bin/sh", "-c"]
          args:
            - |
              set -e
              OUT=/runs/my-sweep/part-$JOB_COMPLETION_INDEX
              RESUME=""
              [ -f "$OUT/manifest.json" ] && RESUME=--resume
              exec foresight sweep --config /config/sweep.toml --out "$OUT" \
                --partition "$JOB_COMPLETION_INDEX/$N" --workers 8 $RESUME
          volumeMounts:
            - { name: runs, mountPath: /runs }
            - { name: config, mountPath: /config }
            # iceoryx2 keeps its shared memory in /dev/shm: give the pod enough of it.
            - { name: shm, mountPath: /dev/shm }
      volumes:
        - name: runs
          persistentVolumeClaim: { claimName: foresight-runs }
        - name: config
          configMap: { name: foresight-sweep-config }
        - name: shm
          emptyDir: { medium: Memory, sizeLimit: 2Gi }
