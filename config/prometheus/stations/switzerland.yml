# uvdose stations scraped by uvdose-stations.yml (file_sd format). `station` may be left out: it
# is then taken from the host name; `site` and `region` are free labels carried to every series.
- targets: ["uvdose-payerne.example.org:8080"]
  labels:
    site: Payerne
    region: plateau
- targets: ["uvdose-davos.example.org:8080"]
  labels:
    station: davos
    site: Davos
    region: alps
- targets: ["10.20.0.17:8080"]
  labels:
    station: Jungfraujoch
    site: Jungfraujoch
    region: alps
