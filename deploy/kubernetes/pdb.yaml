apiVersion: policy/v1
kind: PodDisruptionBudget
metadata:
  name: airdrop-planner
  labels:
    app.kubernetes.io/name: airdrop-planner
spec:
  minAvailable: 1
  selector:
    matchLabels:
      app.kubernetes.io/name: airdrop-planner
