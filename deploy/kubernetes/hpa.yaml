# Scales on CPU against the deployment's request (1 core); scale-down waits 5 minutes of lower load.
apiVersion: autoscaling/v2
kind: HorizontalPodAutoscaler
metadata:
  name: airdrop-planner
  labels:
    app.kubernetes.io/name: airdrop-planner
spec:
  scaleTargetRef:
    apiVersion: apps/v1
    kind: Deployment
    name: airdrop-planner
  minReplicas: 2
  maxReplicas: 10
  metrics:
    - type: Resource
      resource:
        name: cpu
        target:
          type: Utilization
          averageUtilization: 70
  behavior:
    scaleDown:
      stabilizationWindowSeconds: 300
