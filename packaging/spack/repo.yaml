# A Spack package repository holding scrim's recipe:  spack repo add packaging/spack
repo:
  namespace: scrim
