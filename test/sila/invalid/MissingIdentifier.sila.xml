<?xml version="1.0" encoding="utf-8" ?>
<!-- Deliberately invalid (no Identifier, an unknown element): proves labseq_test_sila_fdl_schema_rejects fails on a bad FDL. -->
<Feature SiLA2Version="1.0" FeatureVersion="1.0" Originator="org.labseq" Category="test"
         xmlns="http://www.sila-standard.org"
         xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
         xsi:schemaLocation="http://www.sila-standard.org https://gitlab.com/SiLA2/sila_base/raw/master/schema/FeatureDefinition.xsd">
  <DisplayName>Missing Identifier</DisplayName>
  <Description>Not a valid feature definition.</Description>
  <Command>
    <DisplayName>No identifier either</DisplayName>
  </Command>
</Feature>
