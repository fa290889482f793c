# Alert rules for annulus (checked by `promtool check rules` in the integration tests).
groups:
  - name: annulus
    rules:
      - alert: AnnulusDown
        expr: up{job="annulus"} == 0
        for: 2m
        labels: {severity: critical}
        annotations:
          summary: "annulus server {{ $labels.instance }} is not scraped"

      - alert: AnnulusHighResonanceRiskRate
        # More than a fifth of the predictions say HIGH lateral resonance risk: the rig is
        # running near a natural frequency (docs/physics.md sec. 8, 15 % separation rule).
        expr: |
          sum(rate(annulus_resonance_risk_total{level="high"}[5m]))
            / clamp_min(sum(rate(annulus_predictions_total[5m])), 1e-9) > 0.2
        for: 5m
        labels: {severity: warning}
        annotations:
          summary: "{{ $value | humanizePercentage }} of predictions have high resonance risk"

      - alert: AnnulusErrorRate
        # Server-side failures only; INVALID_ARGUMENT and OUT_OF_RANGE are the caller's.
        expr: |
          sum(rate(grpc_server_handled_total{grpc_code=~"Internal|Unknown|Unavailable|DataLoss|DeadlineExceeded|FailedPrecondition"}[5m]))
            / clamp_min(sum(rate(grpc_server_handled_total[5m])), 1e-9) > 0.01
        for: 5m
        labels: {severity: critical}
        annotations:
          summary: "{{ $value | humanizePercentage }} of annulus RPCs fail on the server side"

      - alert: AnnulusPredictP99LatencyHigh
        expr: |
          histogram_quantile(0.99,
            sum by (le) (rate(grpc_server_handling_seconds_bucket{grpc_method="Predict"}[5m]))) > 0.001
        for: 10m
        labels: {severity: warning}
        annotations:
          summary: "Predict p99 latency {{ $value | humanizeDuration }} is above 1 ms"

      - alert: AnnulusRecomputationFailures
        expr: delta(annulus_recomputations{state="failed"}[30m]) > 0
        labels: {severity: warning}
        annotations:
          summary: "{{ $value }} recomputation job(s) failed in the last 30 minutes"

      - alert: AnnulusNoModel
        expr: absent(annulus_model_info == 1) and on() up{job="annulus"} == 1
        for: 5m
        labels: {severity: critical}
        annotations:
          summary: "annulus runs without a model (health NOT_SERVING)"
