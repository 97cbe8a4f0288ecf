# lungstream on Kubernetes: one stream per pod (the stream id is the pod's
# name, through the downward API), a headless Service whose DNS name lists
# the pods' addresses, and a Cyclone DDS profile that discovers by unicast
# through that name (no multicast, which most cluster networks drop).
# Check the invariants here with tests/deploy/check_manifests.py.
apiVersion: v1
kind: ConfigMap
metadata:
  name: lungstream-dds
data:
  # deploy/dds/unicast.xml's settings; the peer is the headless Service.
  cyclonedds.xml: |
    <?xml version="1.0" encoding="UTF-8"?>
    <CycloneDDS xmlns="https://cdds.io/config">
      <Domain id="any">
        <General>
          <AllowMulticast>false</AllowMulticast>
          <MaxMessageSize>65500B</MaxMessageSize>
          <FragmentSize>1344B</FragmentSize>
        </General>
        <Discovery>
          <ParticipantIndex>auto</ParticipantIndex>
          <MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>
          <Peers>
            <Peer address="lungstream.${POD_NAMESPACE}.svc.cluster.local"/>
          </Peers>
          <SPDPInterval>1s</SPDPInterval>
          <LeaseDuration>1500ms</LeaseDuration>
        </Discovery>
        <Internal>
          <SocketReceiveBufferSize max="8MB"/>
          <SocketSendBufferSize max="2MB"/>
        </Internal>
      </Domain>
    </CycloneDDS>
---
apiVersion: v1
kind: Service
metadata:
  name: lungstream
spec:
  clusterIP: None  # headless: the name resolves to every ready pod
  publishNotReadyAddresses: true  # peers must find each other before they are ready
  selector:
    app: lungstream-server
  ports:
    - name: metrics
      port: 9464
      protocol: TCP
---
apiVersion: apps/v1
kind: Deployment
metadata:
  name: lungstream-server
spec:
  replicas: 2
  selector:
    matchLabels:
      app: lungstream-server
  template:
    metadata:
      labels:
        app: lungstream-server
    spec:
      securityContext:
        runAsNonRoot: true
        runAsUser: 10001
        runAsGroup: 10001
      containers:
        - name: server
          image: lungstream:latest
          imagePullPolicy: IfNotPresent
          env:
            - name: LUNGSTREAM_STREAM_ID
              valueFrom:
                fieldRef:
                  fieldPath: metadata.name
            - name: POD_NAMESPACE
              valueFrom:
                fieldRef:
                  fieldPath: metadata.namespace
            - name: CYCLONEDDS_URI
              value: file:///etc/lungstream/dds-k8s/cyclonedds.xml
            # The kubelet probes the pod's address, not loopback.
            - name: LUNGSTREAM_METRICS_ADDRESS
              value: 0.0.0.0
            - name: LUNGSTREAM_METRICS_PORT
              value: "9464"
          ports:
            - name: metrics
              containerPort: 9464
          readinessProbe:
            httpGet:
              path: /readyz
              port: metrics
            periodSeconds: 2
            failureThreshold: 2
          livenessProbe:
            httpGet:
              path: /healthz
              port: metrics
            initialDelaySeconds: 30
            periodSeconds: 10
          resources:
            requests:
              cpu: "1"
              memory: 512Mi
            limits:
              cpu: "2"
              memory: 1Gi
          securityContext:
            readOnlyRootFilesystem: true
            allowPrivilegeEscalation: false
            capabilities:
              drop: ["ALL"]
          volumeMounts:
            - name: dds
              mountPath: /etc/lungstream/dds-k8s
              readOnly: true
      volumes:
        - name: dds
          configMap:
            name: lungstream-dds
