# Zero to JupyterHub (Helm chart "jupyterhub", 4.x) for a course of several hundred students.
#
#   helm upgrade --install course jupyterhub/jupyterhub --version 4.x.y \
#        --namespace course --create-namespace --values lab/z2jh/values.yaml
#
# ON PAPER: not deployed here (no Kubernetes on the course's machines). What is MEASURED
# comes from lab/load_test.py on one 2-core, 24 GiB machine (lab/README.md, "Load"); what is
# ASSUMED is marked so. Sizing per student, from those figures:
#   memory  MEASURED: server 117 MiB + lesson-01 kernel 194-234 MiB unique (USS), i.e.
#           0.31-0.35 GiB per student; ASSUMED: heavier lessons (07 rough roads, 08 design
#           maps) up to ~2x that. -> guarantee 512M (what the scheduler packs by), limit 1G.
#   CPU     MEASURED: all cells of lesson 01 cost ~7 s of kernel CPU, a slider move ~8 ms;
#           students dragging at once on 2 cores: update latency median 23 ms, p95 95 ms
#           with 10; 62 ms, p95 233 ms with 30 (the limit of 2 cores).
#           A class logging in together is the peak (server starts + "run all").
#           -> guarantee 0.05 (ASSUMED duty cycle: most of a lab is reading), limit 1.
#   nodes   ASSUMED for 300 students at once: nodes of 8 vCPU / 32 GiB hold ~55 students by
#           memory guarantee (the binding figure; CPU at about 10 students per core, the
#           rule derived from the measurements, would allow about 80); plan 6 such nodes,
#           autoscaled, plus 10 placeholders.

hub:
  config:
    JupyterHub:
      # ASSUMED: the university's single sign-on through OAuth2/OIDC; the lab's shared
      # password (lab/jupyterhub_config.py) is for one room, not for a department.
      authenticator_class: generic-oauth
      admin_access: false
    GenericOAuthenticator:
      client_id: CHANGE-ME
      client_secret: CHANGE-ME
      oauth_callback_url: https://course.example.edu/hub/oauth_callback
      authorize_url: https://sso.example.edu/oauth2/authorize
      token_url: https://sso.example.edu/oauth2/token
      userdata_url: https://sso.example.edu/oauth2/userinfo
      username_claim: preferred_username
      allowed_groups: [suspension-course]
      manage_groups: true
      scope: [openid, profile, groups]
  # The hub's database on a volume (sqlite is enough for several hundred users).
  db:
    type: sqlite-pvc
    pvc:
      storage: 1Gi

proxy:
  https:
    enabled: true
    hosts: [course.example.edu]
    letsencrypt:
      contactEmail: course-admin@example.edu

singleuser:
  image:
    # Built from lab/z2jh/Dockerfile (the course environment, library installed non-editable).
    name: REGISTRY/suspension-course
    tag: VERSION
  defaultUrl: /lab
  cmd: jupyterhub-singleuser
  # Each student's own copy of the lessons on their own volume, made on the first start.
  lifecycleHooks:
    postStart:
      exec:
        command: [copy-lessons]
  storage:
    type: dynamic
    capacity: 1Gi          # lessons ~5 MB; students' outputs and saved figures
    homeMountPath: /home/jovyan
  memory:
    guarantee: 512M        # MEASURED 0.31-0.35 GiB per student (lesson 01) + ASSUMED headroom
    limit: 1G              # the same limit as the one-machine lab
  cpu:
    guarantee: 0.05        # ASSUMED duty cycle of a lab; MEASURED bursts in lab/README.md
    limit: 1
  startTimeout: 300        # MEASURED: a class arriving at once makes server starts slow
  networkPolicy:
    enabled: true          # no egress the lessons do not need
    egressAllowRules:
      privateIPs: false
      nonPrivateIPs: false
      dnsPortsPrivateIPs: true

scheduling:
  userScheduler:
    enabled: true          # pack students onto few nodes so that idle nodes can scale down
  podPriority:
    enabled: true
  userPlaceholder:
    enabled: true
    replicas: 10           # warm room for the next 10 logins at the start of a lab
  userPods:
    nodeAffinity:
      matchNodePurpose: require

prePuller:
  hook:
    enabled: true          # the image is on every node before a lab starts
  continuous:
    enabled: true

cull:
  enabled: true            # the same idle culler as the one-machine lab
  timeout: 3600            # [s] idle servers stop after an hour; their volumes stay
  every: 300               # [s]
  maxAge: 28800            # [s] no server runs longer than a working day
