# Grafana datasource provisioning: the Prometheus of deploy/prometheus/prometheus.yml.
apiVersion: 1
datasources:
  - name: Prometheus
    type: prometheus
    uid: annulus-prometheus
    access: proxy
    url: http://127.0.0.1:9090
    isDefault: true
