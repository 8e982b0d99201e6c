# Sourced by the README table generators (size-table.sh, cost-table.sh):
# replace_readme_section NAME TABLE README TAG
#   replaces what lies between <!-- NAME:begin --> and <!-- NAME:end --> in
#   README with the file TABLE (README is rewritten only when it changes);
#   without both markers, prints TABLE. TAG prefixes the messages.
replace_readme_section() {
  _name=$1 _table=$2 _readme=$3 _tag=$4
  if [ -f "$_readme" ] && grep -q "<!-- $_name:begin -->" "$_readme" && grep -q "<!-- $_name:end -->" "$_readme"; then
    awk -v tf="$_table" -v b="<!-- $_name:begin -->" -v e="<!-- $_name:end -->" '
      index($0, b) { print; while ((getline l < tf) > 0) print l; skip = 1; next }
      index($0, e) { skip = 0 }
      !skip { print }' "$_readme" > "$_table.readme"
    if ! cmp -s "$_table.readme" "$_readme"; then cp "$_table.readme" "$_readme"; fi
    rm -f "$_table.readme"
    echo "$_tag: $(basename "$_readme") updated"
  else
    cat "$_table"
    echo "$_tag: $(basename "$_readme") has no $_name markers; table printed above"
  fi
}
