#!/usr/bin/env python3
"""Converts d3-celestial's data/stars.6.json (GeoJSON) into bright_stars.csv.

    npm pack d3-celestial@0.7.35 && tar xzf d3-celestial-0.7.35.tgz    (in a scratch folder)
    python3 convert_d3_celestial_stars.py package/data/stars.6.json > bright_stars.csv

Each GeoJSON feature is one star: "id" its Hipparcos number, properties.mag
its visual magnitude, geometry.coordinates [lon, lat] in degrees, where lon
is the right ascension folded into (-180, 180] and lat the declination
(ICRS, epoch J2000.0). The CSV keeps the four numbers, the right ascension
brought back into [0, 360), with the file's own four decimals.
"""
import json
import sys
from decimal import Decimal


def main(path):
    features = json.load(open(path, encoding="utf-8"))["features"]
    print("# Bright-star list: every star of d3-celestial 0.7.35 data/stars.6.json (Hipparcos,")
    print("# visual magnitude <= 6), converted by convert_d3_celestial_stars.py (see README.md).")
    print("# hip: Hipparcos number; ra_deg, dec_deg: ICRS, epoch J2000.0, degrees; mag: visual magnitude.")
    print("hip,ra_deg,dec_deg,mag")
    for f in features:
        lon, lat = (Decimal(repr(c)) for c in f["geometry"]["coordinates"])
        ra = lon + 360 if lon < 0 else lon
        if ra >= 360:
            ra -= 360
        print(f"{int(f['id'])},{ra:.4f},{lat:.4f},{Decimal(repr(f['properties']['mag'])):.2f}")


if __name__ == "__main__":
    main(sys.argv[1])
