# airdrop-planner: the stateless HTTP service, two replicas behind service.yaml, scaled by hpa.yaml.
apiVersion: apps/v1
kind: Deployment
metadata:
  name: airdrop-planner
  labels:
    app.kubernetes.io/name: airdrop-planner
spec:
  replicas: 2
  selector:
    matchLabels:
      app.kubernetes.io/name: airdrop-planner
  template:
    metadata:
      labels:
        app.kubernetes.io/name: airdrop-planner
      annotations:
        prometheus.io/scrape: "true"
        prometheus.io/port: "8080"
        prometheus.io/path: /metrics
    spec:
      # More than AIRDROP_SHUTDOWN_DELAY + AIRDROP_SHUTDOWN_GRACE (5 s + 20 s), so the service exits
      # by itself before the kubelet sends SIGKILL.
      terminationGracePeriodSeconds: 30
      securityContext:
        runAsNonRoot: true
        runAsUser: 65532 # the distroless image's `nonroot` user
        runAsGroup: 65532
      containers:
        - name: airdrop-planner
          image: registry.example.org/airdrop-planner:0.1.0
          ports:
            - name: http
              containerPort: 8080
          env:
            - name: AIRDROP_SHUTDOWN_DELAY # keep serving while the endpoints drop the pod
              value: 5s
            - name: AIRDROP_SHUTDOWN_GRACE
              value: 20s
            - name: AIRDROP_LOG_FORMAT
              value: json
            - name: AIRDROP_WORKERS # heavy requests on one core; the event loop keeps the rest
              value: "1"
            - name: TOKIO_WORKER_THREADS # the event loop's threads (else one per core of the node)
              value: "2"
            - name: AIRDROP_TERRAIN # the elevation models, from the read-only volume below
              value: /terrain
            - name: AIRDROP_TERRAIN_MAX_BYTES # 128 MiB of samples (4 bytes each), within the memory limit
              value: "134217728"
          volumeMounts:
            - name: terrain
              mountPath: /terrain
              readOnly: true
          livenessProbe:
            httpGet:
              path: /healthz
              port: http
            periodSeconds: 10
            failureThreshold: 3
          readinessProbe:
            httpGet:
              path: /readyz
              port: http
            periodSeconds: 2
            failureThreshold: 1
          resources:
            # The memory figures come from README.md's worst case of the default budgets
            # (--output-budget, --upload-budget-bytes, --answer-budget-bytes, --max-connections)
            # with one worker and two event-loop threads, about 470 MB, plus the elevation models'
            # AIRDROP_TERRAIN_MAX_BYTES (128 MiB): keep them in step with it if the budgets,
            # AIRDROP_WORKERS, TOKIO_WORKER_THREADS or the terrain budget change.
            requests:
              cpu: "1"
              memory: 256Mi
            limits:
              memory: 768Mi
          securityContext:
            readOnlyRootFilesystem: true
            allowPrivilegeEscalation: false
            capabilities:
              drop:
                - ALL
      volumes:
        - name: terrain
          persistentVolumeClaim:
            claimName: airdrop-planner-terrain
            readOnly: true
