apiVersion: v1
kind: Service
metadata:
  name: airdrop-planner
  labels:
    app.kubernetes.io/name: airdrop-planner
spec:
  type: ClusterIP
  selector:
    app.kubernetes.io/name: airdrop-planner
  ports:
    - name: http
      port: 80
      targetPort: http
