# Grafana dashboard provisioning: loads deploy/grafana/dashboards/*.json.
apiVersion: 1
providers:
  - name: annulus
    folder: annulus
    type: file
    disableDeletion: true
    options:
      path: /etc/annulus/grafana/dashboards
